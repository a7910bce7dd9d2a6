# Test suites: one executable per area, every Catch2 test case registered with CTest and labelled.
add_library(volart_test_main OBJECT support/catch_main.cpp)
target_link_libraries(volart_test_main PUBLIC Catch2::Catch2)
target_include_directories(volart_test_main PUBLIC ${PROJECT_SOURCE_DIR})


# volart_add_test(NAME <exe> LABEL <label> [SLOW] [SET <var>=<value>] SOURCES <file>...)
# Every Catch2 test case becomes a CTest test. Its label comes from its tags: [error] cases are
# labelled "error", [slow] ones "slow" (suites marked SLOW have some), the others <label>. SET
# sets one more environment variable for the suite's default run.
function(volart_add_test)
    cmake_parse_arguments(ARG "SLOW" "NAME;LABEL;SET" "SOURCES" ${ARGN})
    add_executable(${ARG_NAME} ${ARG_SOURCES})
    target_include_directories(${ARG_NAME} PRIVATE ${PROJECT_SOURCE_DIR})
    target_link_libraries(${ARG_NAME} PRIVATE volart volart_test_main Catch2::Catch2
                                              OpenCL::OpenCL volart_warnings)
    target_compile_options(${ARG_NAME} PRIVATE -Wno-deprecated-declarations -Wno-ignored-attributes)
    target_compile_definitions(${ARG_NAME} PRIVATE
        VOLART_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
        VOLART_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    if(ARG_SLOW)
        volart_discover_tests(${ARG_NAME} ${ARG_LABEL} SLOW SET "${ARG_SET}")
    else()
        volart_discover_tests(${ARG_NAME} ${ARG_LABEL} SET "${ARG_SET}")
    endif()
endfunction()

# volart_discover_tests(<target> <label> [SLOW] [SET <var>=<value>]): the tag-to-label rule above
# for any Catch2 target. (One variable, as a modification: Catch's discovery splits a list given
# as one property's value into separate arguments.)
function(volart_discover_tests target label)
    cmake_parse_arguments(ARG "SLOW" "SET" "" ${ARGN})
    set(env ENVIRONMENT "POCL_CACHE_DIR=${PROJECT_BINARY_DIR}/pocl-cache")
    if(ARG_SET)
        string(REPLACE "=" "=set:" modification "${ARG_SET}")
        list(APPEND env ENVIRONMENT_MODIFICATION "${modification}")
    endif()
    catch_discover_tests(${target} TEST_SPEC "[error]" PROPERTIES LABELS error ${env})
    if(ARG_SLOW)
        catch_discover_tests(${target} TEST_SPEC "[slow]" PROPERTIES LABELS slow ${env})
    endif()
    catch_discover_tests(${target} TEST_SPEC "~[error]~[slow]" PROPERTIES LABELS ${label} ${env})
endfunction()

volart_add_test(NAME test_core LABEL kernel SOURCES core/test_context.cpp)
volart_add_test(NAME test_model LABEL kernel SOURCES
    model/test_control.cpp model/test_convert.cpp model/test_cvg.cpp model/test_expression.cpp
    model/test_chain.cpp model/test_filters.cpp model/test_lookup.cpp model/test_noise.cpp model/test_probe.cpp
    model/test_procedural.cpp model/test_smooth.cpp model/test_stroke.cpp)
# A kernel suite again at each other width of the CPU kernels' vector code (kernels/common/lanes.clh:
# 1 is what GPUs run, 4 what SSE and NEON devices pick, 8 AVX2's native width), which the test
# device does not pick itself (VOLART_FILTER_LANES). (Catch names the file of discovered tests after the
# spec and the extra arguments, not the prefix: the run's name, Catch's --name, keeps them apart.)
function(volart_add_lanes_runs target)
    foreach(lanes IN ITEMS 1 4 8)
        catch_discover_tests(${target} TEST_SPEC "~[slow]~[error]" TEST_PREFIX "lanes${lanes}: "
                             EXTRA_ARGS --name lanes${lanes}
                             PROPERTIES LABELS kernel
                                        ENVIRONMENT "POCL_CACHE_DIR=${PROJECT_BINARY_DIR}/pocl-cache"
                                        ENVIRONMENT_MODIFICATION "VOLART_FILTER_LANES=set:${lanes}")
    endforeach()
endfunction()
volart_add_lanes_runs(test_model)
# The default run marches rays at 16 lanes on any test machine (AVX2 and AVX-512 devices' own);
# the pipeline and regression suites run the device's own.
volart_add_test(NAME test_render LABEL kernel SET VOLART_RAY_LANES=16 SOURCES
    render/test_curvature.cpp render/test_hypertexture.cpp render/test_image_buffers.cpp
    render/test_npr.cpp
    render/test_nan_fill.cpp render/test_occupancy.cpp
    render/test_raycast.cpp render/test_render_filters.cpp)
target_link_libraries(test_render PRIVATE OpenImageIO::OpenImageIO)
volart_add_lanes_runs(test_render)
volart_add_test(NAME test_pipeline LABEL pipeline SLOW SOURCES
    pipeline/test_animation.cpp pipeline/test_pipeline.cpp pipeline/test_scene.cpp
    pipeline/test_scene_model.cpp pipeline/test_slices.cpp)
target_link_libraries(test_pipeline PRIVATE OpenImageIO::OpenImageIO)  # writes the slices it reads

volart_add_test(NAME test_image LABEL kernel SOURCES image/test_depth_curvature.cpp
    image/test_image_filters.cpp image/test_outline.cpp image/test_repaint.cpp)
volart_add_lanes_runs(test_image)

add_subdirectory(io)
volart_add_test(NAME test_distance LABEL kernel SOURCES distance/test_edt.cpp)
volart_add_lanes_runs(test_distance)  # the surface mode's seeding takes the filters' lanes

# volart distance, as a user runs it: the CT head (1 x 1 x 2), an iso-value with no surface, and
# usage errors.
set(distance_env "POCL_CACHE_DIR=${PROJECT_BINARY_DIR}/pocl-cache")
set(distance_ct "${PROJECT_SOURCE_DIR}/data/cthead.nrrd")
file(MAKE_DIRECTORY "${PROJECT_BINARY_DIR}/cli-out")
add_test(NAME cli_distance_cthead
         COMMAND volart_cli distance "${distance_ct}" --iso 1000 --signed
                 -o "${PROJECT_BINARY_DIR}/cli-out/cthead_distance.nrrd")
set_tests_properties(cli_distance_cthead PROPERTIES LABELS pipeline ENVIRONMENT "${distance_env}"
                     PASS_REGULAR_EXPRESSION "wrote .*cthead_distance\\.nrrd")
add_test(NAME cli_distance_no_surface_warns
         COMMAND volart_cli distance "${distance_ct}" --iso 5000 --mode voxel
                 -o "${PROJECT_BINARY_DIR}/cli-out/cthead_no_surface.nrrd")
set_tests_properties(cli_distance_no_surface_warns PROPERTIES LABELS error
                     ENVIRONMENT "${distance_env}" PASS_REGULAR_EXPRESSION
                     "iso-value 5000 is outside the data range 0 \\.\\. 3272.*\\+inf everywhere")
add_test(NAME cli_distance_needs_iso COMMAND volart_cli distance "${distance_ct}" -o x.nrrd)
add_test(NAME cli_distance_bad_mode
         COMMAND volart_cli distance "${distance_ct}" --iso 1 --mode chamfer -o x.nrrd)
set_tests_properties(cli_distance_needs_iso cli_distance_bad_mode PROPERTIES LABELS error
                     ENVIRONMENT "${distance_env}" WILL_FAIL TRUE)

# volart image, as a user restyles a render: the default scene's EXR stippled; and a PNG, which
# lacks the depth and shade buffers that the passes need, refused with their names.
set(image_out "${PROJECT_BINARY_DIR}/cli-out/image")
add_test(NAME cli_image_restyle
         COMMAND sh -c "'$<TARGET_FILE:volart_cli>' render -o '${image_out}' && '$<TARGET_FILE:volart_cli>' image '${PROJECT_SOURCE_DIR}/examples/image_stages/stipple.json' '${image_out}/default.exr' -o '${image_out}'")
set_tests_properties(cli_image_restyle PROPERTIES LABELS pipeline ENVIRONMENT "${distance_env}"
                     PASS_REGULAR_EXPRESSION "wrote .*default_stipple\\.png")
add_test(NAME cli_image_needs_buffers
         COMMAND sh -c "'$<TARGET_FILE:volart_cli>' render -o '${image_out}' >/dev/null && '$<TARGET_FILE:volart_cli>' image '${PROJECT_SOURCE_DIR}/examples/image_stages/stipple.json' '${image_out}/default.png' -o '${image_out}'")
set_tests_properties(cli_image_needs_buffers PROPERTIES LABELS error ENVIRONMENT "${distance_env}"
                     PASS_REGULAR_EXPRESSION "default\\.png: image\\[0\\]: repaint: needs the 'depth' buffer \\(it has: color\\)")

# Faults a CLI run survives (tests/pipeline/faults.sh): a full disk, a read-only folder, SIGKILL
# during a write, two processes writing one output with one fresh kernel cache.
add_test(NAME cli_faults
         COMMAND sh "${PROJECT_SOURCE_DIR}/tests/pipeline/faults.sh" "$<TARGET_FILE:volart_cli>"
                 "${PROJECT_BINARY_DIR}/cli-out/faults")
set_tests_properties(cli_faults PROPERTIES LABELS error ENVIRONMENT "${distance_env}"
                     PASS_REGULAR_EXPRESSION "all faults survived")

# volart animate, as a user or a scheduler runs it: two halves as two processes equal one run,
# an interrupted run resumes; --video without ffmpeg is refused before any frame is rendered; and,
# where ffmpeg is installed (./quickstart test installs it), the frames encoded as a GIF.
set(animate_scene "${PROJECT_SOURCE_DIR}/tests/pipeline/data/animated_blobs.json")
set(animate_out "${PROJECT_BINARY_DIR}/cli-out/animate")
add_test(NAME cli_animate_shared
         COMMAND sh "${PROJECT_SOURCE_DIR}/tests/pipeline/animate_shared.sh"
                 "$<TARGET_FILE:volart_cli>" "${animate_scene}" "${animate_out}/shared")
set_tests_properties(cli_animate_shared PROPERTIES LABELS pipeline ENVIRONMENT "${distance_env}"
                     PASS_REGULAR_EXPRESSION "halves and resume match one run")
add_test(NAME cli_animate_video_needs_ffmpeg
         COMMAND ${CMAKE_COMMAND} -E env PATH=/nonexistent
                 "$<TARGET_FILE:volart_cli>" animate "${animate_scene}"
                 -o "${animate_out}/no-ffmpeg" --video "${animate_out}/no-ffmpeg.mp4")
set_tests_properties(cli_animate_video_needs_ffmpeg PROPERTIES LABELS error
                     ENVIRONMENT "${distance_env}" PASS_REGULAR_EXPRESSION
                     "--video needs ffmpeg, which is not on the PATH \\(Debian: apt-get install ffmpeg\\)")
find_program(FFPROBE ffprobe)
if(FFPROBE)
    add_test(NAME cli_animate_video
             COMMAND sh -c "rm -rf '${animate_out}/video' '${animate_out}/blobs.gif' && '$<TARGET_FILE:volart_cli>' animate '${animate_scene}' -o '${animate_out}/video' --video '${animate_out}/blobs.gif' --quiet && '${FFPROBE}' -v error -count_frames -show_entries stream=nb_read_frames,width,height -of csv=p=0 '${animate_out}/blobs.gif'")
    set_tests_properties(cli_animate_video PROPERTIES LABELS pipeline ENVIRONMENT "${distance_env}"
                         PASS_REGULAR_EXPRESSION "^96,80,8\n$")
else()
    message(STATUS "ffprobe not found: the test of volart animate --video is left out "
                   "(./quickstart test installs ffmpeg)")
endif()
add_subdirectory(regression)
