# Regression images: every scene of examples/scenes rendered at 128 pixels (the longer side) and
# compared with references/<scene>.png by PSNR, at least 50 dB. The same machine renders the same
# bytes; the CPU kernels at 1 and 8 lanes instead of 16 stay above 83 dB, while the CT head DVR with
# its key light 11 % dimmer falls to 33.7 dB (docs/reliability.md). A scene without a reference
# fails; references are made and changed only by update.sh, with the reason in the commit.
add_executable(regression_render regression_render.cpp)
target_include_directories(regression_render PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(regression_render PRIVATE volart OpenImageIO::OpenImageIO volart_warnings)
target_compile_options(regression_render PRIVATE -Wno-deprecated-declarations)

file(GLOB regression_scenes CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/examples/scenes/*.json")
foreach(scene IN LISTS regression_scenes)
    get_filename_component(name "${scene}" NAME_WE)
    add_test(NAME regression_${name}
             COMMAND regression_render "${scene}"
                     "${CMAKE_CURRENT_SOURCE_DIR}/references/${name}.png" 50
                     --keep "${PROJECT_BINARY_DIR}/regression")
    set_tests_properties(regression_${name} PROPERTIES LABELS regression
                         ENVIRONMENT "POCL_CACHE_DIR=${PROJECT_BINARY_DIR}/pocl-cache")
endforeach()

# Determinism across runs: three scenes with random strokes, blue-noise stipples and pen strokes,
# rendered twice by volart render at full size in separate processes, give the same PNG and EXR
# bytes.
add_test(NAME determinism_across_runs
         COMMAND sh "${CMAKE_CURRENT_SOURCE_DIR}/determinism.sh" "$<TARGET_FILE:volart_cli>"
                 "${PROJECT_BINARY_DIR}/determinism"
                 "${PROJECT_SOURCE_DIR}/examples/scenes/fig4d_strokes.json"
                 "${PROJECT_SOURCE_DIR}/examples/scenes/ct_head_stipple.json"
                 "${PROJECT_SOURCE_DIR}/examples/scenes/fig10_pen_and_ink.json")
set_tests_properties(determinism_across_runs PROPERTIES LABELS regression
                     ENVIRONMENT "POCL_CACHE_DIR=${PROJECT_BINARY_DIR}/pocl-cache"
                     PASS_REGULAR_EXPRESSION "3 scenes rendered twice: the same bytes")
