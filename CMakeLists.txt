# volart: artistic modelling and rendering of volume datasets on OpenCL.
cmake_minimum_required(VERSION 3.20)
project(volart VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(VOLART_BUILD_TESTS "Build the Catch2 test suites" ON)
option(VOLART_BUILD_EXAMPLES "Build the examples and benchmarks" ON)
option(VOLART_FUZZ "Build the libFuzzer targets of the file readers (clang; the fuzz preset)" OFF)

find_package(OpenCL REQUIRED)
find_package(glm CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(ZLIB REQUIRED)
find_package(BZip2 REQUIRED)  # NRRD's encoding: bzip2, as Teem reads it
list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
find_package(NIFTI2 REQUIRED)  # NIfTI-1/2 volumes (cmake/FindNIFTI2.cmake says why a find module)
find_package(OpenVDB REQUIRED)  # .vdb volumes (cmake/FindOpenVDB.cmake says why a find module)
find_package(OpenImageIO CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)  # the command line's parsing, --help per command
# Debian 12's OpenImageIO config lists /usr/include/opencv4 although OpenCV is no dependency; CMake then
# refuses to generate ("includes non-existent path"). Drop that entry (shared/design/environment.md).
foreach(prop INTERFACE_INCLUDE_DIRECTORIES INTERFACE_SYSTEM_INCLUDE_DIRECTORIES)
    get_target_property(dirs OpenImageIO::OpenImageIO ${prop})
    if(dirs)
        list(FILTER dirs EXCLUDE REGEX "opencv")
        set_target_properties(OpenImageIO::OpenImageIO PROPERTIES ${prop} "${dirs}")
    endif()
endforeach()

# Warnings for our own targets only. GCC 12 reports false -Wrestrict warnings inside libstdc++ for
# `"literal" + std::string` (GCC bug 105651), so that one is off.
add_library(volart_warnings INTERFACE)
target_compile_options(volart_warnings INTERFACE -Wall -Wextra -Wpedantic -Wno-missing-field-initializers
                       $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)

if(VOLART_BUILD_TESTS)
    find_package(Catch2 REQUIRED)
    include(CTest)
    include(Catch)
endif()

include(cmake/VolartKernels.cmake)

add_subdirectory(host/io)

# The library: everything that runs passes on a device.
add_library(volart
    host/core/context.cpp
    host/core/volume.cpp
    host/distance/edt.cpp
    host/image/depth_curvature.cpp
    host/image/image_filters.cpp
    host/image/outline.cpp
    host/image/blue_noise.cpp
    host/image/repaint.cpp
    host/model/chain.cpp
    host/model/control.cpp
    host/model/convert.cpp
    host/model/cvg.cpp
    host/model/distort.cpp
    host/model/expression.cpp
    host/model/lookup.cpp
    host/model/materialise.cpp
    host/model/probe.cpp
    host/model/procedural.cpp
    host/model/scale.cpp
    host/model/smooth.cpp
    host/model/stroke.cpp
    host/model/transfer_function.cpp
    host/image_io/image_file.cpp
    host/image_io/slice_stack.cpp
    host/render/camera.cpp
    host/render/image_buffers.cpp
    host/render/gradient.cpp
    host/render/image_plane.cpp
    host/render/nan_fill.cpp
    host/render/npr.cpp
    host/render/occupancy.cpp
    host/render/raycast.cpp
    host/render/render_filters.cpp
    host/scene/animation.cpp
    host/scene/camera_spec.cpp
    host/scene/image_parse.cpp
    host/scene/model_parse.cpp
    host/scene/render_parse.cpp
    host/scene/scene.cpp
)
volart_embed_kernels(TARGET volart
    KERNELS distance/edt image/adjust image/blur image/composite image/depth_curvature
            image/outline image/posterize image/repaint image/sobel image/unsharp
            model/chain model/convert model/cvg model/distort model/lookup model/materialise model/procedural
            model/probe model/scale model/smooth model/stroke
            render/gradient render/nan_fill render/npr_strokes render/occupancy render/raycast render/raycast_packets
            render/splat
            render/step_table
    HEADERS image/repaint_layout.h image/pixels.clh common/bspline.clh common/ink.clh
            common/control.clh common/cvg.clh common/lanes.clh common/noise.clh common/packet.clh
            common/pow.clh common/procedure.clh common/random.clh common/shading.clh common/transfer.clh
            common/volume.clh render/hypertexture.clh render/march.clh render/march_dvr.clh
            render/march_iso.clh render/march_mip.clh render/ray.clh render/render_layout.h
            render/result.clh render/sample.clh render/sample_filters.clh
)
# kernels/ too: the parameter layouts shared with OpenCL C include each other as the kernels do
# ("render/render_layout.h").
target_include_directories(volart
    PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
    PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/kernels)
target_link_libraries(volart
    PUBLIC volart_io glm::glm ${CMAKE_DL_LIBS}
    PRIVATE OpenCL::OpenCL nlohmann_json::nlohmann_json $<BUILD_INTERFACE:volart_warnings>)
# PNG and EXR through OpenImageIO in a module loaded on first use (host/image_io/image_file.hpp
# says why): this build's path and the installed one are where volart looks after
# VOLART_IMAGE_MODULE and the running executable's folder.
add_library(volart_image_io MODULE host/image_io/oiio_module.cpp)
target_include_directories(volart_image_io PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(volart_image_io PRIVATE OpenImageIO::OpenImageIO volart_io volart_warnings)
set_target_properties(volart_image_io PROPERTIES CXX_VISIBILITY_PRESET hidden)
include(GNUInstallDirs)
target_compile_definitions(volart PRIVATE
    VOLART_IMAGE_MODULE_NAME="$<TARGET_FILE_NAME:volart_image_io>"
    VOLART_IMAGE_MODULE_BUILD="$<TARGET_FILE:volart_image_io>"
    VOLART_IMAGE_MODULE_INSTALL="${CMAKE_INSTALL_FULL_LIBDIR}/volart/$<TARGET_FILE_NAME:volart_image_io>"
    VOLART_IMAGE_MODULE_RELATIVE="${CMAKE_INSTALL_LIBDIR}/volart/$<TARGET_FILE_NAME:volart_image_io>")
add_dependencies(volart volart_image_io)
# The OpenCL C++ bindings warn about their own deprecated 1.x entry points.
target_compile_options(volart PRIVATE -Wno-deprecated-declarations -Wno-ignored-attributes)

add_executable(volart_cli host/cli/main.cpp host/cli/animate.cpp)
set_target_properties(volart_cli PROPERTIES OUTPUT_NAME volart)
target_include_directories(volart_cli PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(volart_cli PRIVATE volart CLI11::CLI11 volart_warnings)
target_compile_definitions(volart_cli PRIVATE VOLART_VERSION="${PROJECT_VERSION}")

# `cmake --install build --prefix P`: the libraries, headers, CLI, image module and a CMake package,
# so that find_package(volart CONFIG REQUIRED) and target_link_libraries(app PRIVATE volart::volart)
# work (tests/package builds an outside project against it). The libraries are static: the package
# finds what they link (volartConfig.cmake.in).
include(CMakePackageConfigHelpers)
install(TARGETS volart volart_io EXPORT volartTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS volart_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS volart_image_io LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/volart)
install(DIRECTORY include/volart DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
set(volart_package_dir ${CMAKE_INSTALL_LIBDIR}/cmake/volart)
install(EXPORT volartTargets NAMESPACE volart:: DESTINATION ${volart_package_dir})
configure_package_config_file(cmake/volartConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/volartConfig.cmake
                              INSTALL_DESTINATION ${volart_package_dir})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/volartConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/volartConfig.cmake ${PROJECT_BINARY_DIR}/volartConfigVersion.cmake
              cmake/FindNIFTI2.cmake cmake/FindOpenVDB.cmake
        DESTINATION ${volart_package_dir})

if(VOLART_BUILD_EXAMPLES)
    add_subdirectory(examples)
endif()

if(VOLART_BUILD_TESTS)
    add_subdirectory(tests)
endif()
if(VOLART_FUZZ)
    add_subdirectory(tests/fuzz)
endif()

# The command line, exercised as a user runs it: exit codes and messages.
if(VOLART_BUILD_TESTS)
    set(cli_env "POCL_CACHE_DIR=${PROJECT_BINARY_DIR}/pocl-cache")
    set(data_dir "${PROJECT_SOURCE_DIR}/data")
    add_test(NAME cli_info_cthead COMMAND volart_cli info "${data_dir}/cthead.nrrd")
    set_tests_properties(cli_info_cthead PROPERTIES
        PASS_REGULAR_EXPRESSION "sizes: +256 256 113.*type: +short.*spacing: +1 1 2.*encoding: +gzip.*range: +0 \\.\\. 3272")
    # A multi-channel file: the names, then one stats line per channel.
    add_test(NAME cli_info_channels COMMAND volart_cli info
             "${PROJECT_SOURCE_DIR}/tests/io/data/two_channels.nrrd")
    set_tests_properties(cli_info_channels PROPERTIES
        PASS_REGULAR_EXPRESSION "channels: +geo opacity\n.*sizes: +2 2 1 .*spacing: +0.5 0.5 2.*geo: +range 0 \\.\\. 3, mean 1\\.5\nopacity: +range 0\\.25 \\.\\. 1, mean 0\\.625\n")
    # A NIfTI-1 file (nibabel wrote it: INT16, scl_slope 0.5, scl_inter 10, sform code 2 over a
    # qform): sizes, the scaled type, the sform's placement and the scaled range.
    add_test(NAME cli_info_nifti COMMAND volart_cli info
             "${PROJECT_SOURCE_DIR}/tests/io/data/small_scaled.nii.gz")
    set_tests_properties(cli_info_nifti PROPERTIES LABELS "io"
        PASS_REGULAR_EXPRESSION "format: +NIfTI-1 \\(gzip\\)\nsizes: +4 3 2 .*type: +float \\(stored as INT16, scaled\\)\nscaling: +value \\* 0\\.5 \\+ 10\nspacing: +1\\.5 2 3\norigin: +10 -20 5\naxis 0: +0 1 0\naxis 1: +-1 0 0\n.*placement: +sform \\(sform_code 2, qform_code 1\\); world RAS\\+, units mm\n.*range: +7\\.5 \\.\\. 19\nmean: +13\\.25")
    # The CMake package, as a user's project finds it after `cmake --install`.
    add_test(NAME package_outside_project
             COMMAND bash "${PROJECT_SOURCE_DIR}/tests/package/build_outside.sh" "${PROJECT_BINARY_DIR}"
                     "${PROJECT_SOURCE_DIR}" "${PROJECT_SOURCE_DIR}/data/cthead.nrrd")
    set_tests_properties(package_outside_project PROPERTIES LABELS pipeline ENVIRONMENT "${cli_env}"
                         PASS_REGULAR_EXPRESSION "outside project built and run against")
    add_test(NAME cli_render_default COMMAND volart_cli render -o "${PROJECT_BINARY_DIR}/cli-out")
    set_tests_properties(cli_render_default PROPERTIES
        PASS_REGULAR_EXPRESSION "device: .*wrote .*default\\.png.*wrote .*default\\.exr")
    add_test(NAME cli_devices COMMAND volart_cli devices)
    set_tests_properties(cli_devices PROPERTIES PASS_REGULAR_EXPRESSION "\\[cpu\\]")
    add_test(NAME cli_bad_scene_names_the_file COMMAND volart_cli render "${PROJECT_SOURCE_DIR}/no-such-scene.json")
    set_tests_properties(cli_bad_scene_names_the_file PROPERTIES
        PASS_REGULAR_EXPRESSION "volart: error: .*no-such-scene.json: cannot open the scene file")
    # Without the image module (host/image_io/image_file.hpp) a render says what is missing and
    # where to point VOLART_IMAGE_MODULE.
    add_test(NAME cli_render_no_image_module COMMAND volart_cli render -o "${PROJECT_BINARY_DIR}/cli-out-no-module")
    set_tests_properties(cli_render_no_image_module PROPERTIES LABELS "error"
        ENVIRONMENT "${cli_env};VOLART_IMAGE_MODULE=${PROJECT_BINARY_DIR}/no-such-module.so"
        PASS_REGULAR_EXPRESSION "volart: error: .*PNG and EXR files and image slices need volart's image module.*VOLART_IMAGE_MODULE.*no-such-module\\.so")
    add_test(NAME cli_usage_error COMMAND volart_cli render --bogus)
    set_tests_properties(cli_usage_error PROPERTIES WILL_FAIL TRUE)
    # Every command has its --help (exit 0, its options and its own text); --version; a word
    # that names no command is refused with the list of commands.
    add_test(NAME cli_help_each_command
             COMMAND sh -c "for c in render animate image model info devices generate distance; do '$<TARGET_FILE:volart_cli>' $c --help | grep -q \"^Usage: volart $c \\[OPTIONS\\]\" || { echo \"no help for $c\"; exit 1; }; done; echo all commands have help")
    set_tests_properties(cli_help_each_command PROPERTIES LABELS "pipeline"
                         PASS_REGULAR_EXPRESSION "all commands have help")
    add_test(NAME cli_version COMMAND volart_cli --version)
    set_tests_properties(cli_version PROPERTIES LABELS "pipeline"
                         PASS_REGULAR_EXPRESSION "^volart ${PROJECT_VERSION}\n$")
    add_test(NAME cli_unknown_command COMMAND volart_cli rendr scene.json)
    set_tests_properties(cli_unknown_command PROPERTIES LABELS "error" PASS_REGULAR_EXPRESSION
                         "volart: unknown command 'rendr' \\(commands: render animate image")
    # With no OpenCL platform (ocl-icd finds no vendor file) the error names the package to install.
    file(MAKE_DIRECTORY "${PROJECT_BINARY_DIR}/no-opencl-vendors")
    add_test(NAME cli_no_opencl_platform COMMAND volart_cli devices)
    set_tests_properties(cli_no_opencl_platform PROPERTIES
        ENVIRONMENT "OCL_ICD_VENDORS=${PROJECT_BINARY_DIR}/no-opencl-vendors"
        PASS_REGULAR_EXPRESSION "No OpenCL platform found.*pocl-opencl-icd")
    set_tests_properties(cli_info_cthead cli_info_channels cli_render_default cli_devices PROPERTIES
                         LABELS "pipeline" ENVIRONMENT "${cli_env}")
    set_tests_properties(cli_bad_scene_names_the_file cli_usage_error PROPERTIES
                         LABELS "error" ENVIRONMENT "${cli_env}")
    set_tests_properties(cli_no_opencl_platform PROPERTIES LABELS "error")
    # volart generate: an expression materialised into a NRRD, read back by volart info.
    add_test(NAME cli_generate_noise COMMAND volart_cli generate --expr "noise(x, y, z)"
             --size 32 32 32 --spacing 0.1 0.1 0.1 -o "${PROJECT_BINARY_DIR}/cli-generate-noise.nrrd")
    set_tests_properties(cli_generate_noise PROPERTIES PASS_REGULAR_EXPRESSION "wrote .*cli-generate-noise\\.nrrd"
                         FIXTURES_SETUP cli_generated LABELS "pipeline" ENVIRONMENT "${cli_env}")
    add_test(NAME cli_info_generated COMMAND volart_cli info "${PROJECT_BINARY_DIR}/cli-generate-noise.nrrd")
    set_tests_properties(cli_info_generated PROPERTIES FIXTURES_REQUIRED cli_generated LABELS "pipeline"
        PASS_REGULAR_EXPRESSION "sizes: +32 32 32.*type: +float.*spacing: +0.1 0.1 0.1.*range: +-0\\.[0-9]+ \\.\\. 0\\.[0-9]+")
    # volart model: a scene's object with all its channels in one NRRD, read back by volart info.
    add_test(NAME cli_model_small COMMAND volart_cli model
             "${PROJECT_SOURCE_DIR}/tests/pipeline/data/small_model.json"
             -o "${PROJECT_BINARY_DIR}/cli-model-small.nrrd")
    set_tests_properties(cli_model_small PROPERTIES FIXTURES_SETUP cli_modelled LABELS "pipeline"
        ENVIRONMENT "${cli_env}"
        PASS_REGULAR_EXPRESSION "wrote .*cli-model-small\\.nrrd \\(object ball, channels geo opacity red green blue\\)")
    add_test(NAME cli_info_modelled COMMAND volart_cli info "${PROJECT_BINARY_DIR}/cli-model-small.nrrd")
    set_tests_properties(cli_info_modelled PROPERTIES FIXTURES_REQUIRED cli_modelled LABELS "pipeline"
        PASS_REGULAR_EXPRESSION "channels: +geo opacity red green blue.*sizes: +24 20 16.*opacity: +range 0 \\.\\. 0\\.[0-9]+")
    add_test(NAME cli_model_unknown_object COMMAND volart_cli model
             "${PROJECT_SOURCE_DIR}/tests/pipeline/data/small_model.json" --object nope
             -o "${PROJECT_BINARY_DIR}/cli-model-nope.nrrd")
    set_tests_properties(cli_model_unknown_object PROPERTIES LABELS "error"
        PASS_REGULAR_EXPRESSION "volart: --object: no object named 'nope' \\(the scene has: ball\\)")
    add_test(NAME cli_model_no_output COMMAND volart_cli model
             "${PROJECT_SOURCE_DIR}/tests/pipeline/data/small_model.json")
    set_tests_properties(cli_model_no_output PROPERTIES LABELS "error" WILL_FAIL TRUE)
    # The same object as OpenVDB grids (by the extension), listed by volart info.
    add_test(NAME cli_model_vdb COMMAND volart_cli model
             "${PROJECT_SOURCE_DIR}/tests/pipeline/data/small_model.json"
             -o "${PROJECT_BINARY_DIR}/cli-model-small.vdb")
    set_tests_properties(cli_model_vdb PROPERTIES FIXTURES_SETUP cli_modelled_vdb LABELS "io"
        ENVIRONMENT "${cli_env}"
        PASS_REGULAR_EXPRESSION "wrote .*cli-model-small\\.vdb \\(object ball, grids geo density color\\)")
    add_test(NAME cli_info_vdb COMMAND volart_cli info "${PROJECT_BINARY_DIR}/cli-model-small.vdb")
    set_tests_properties(cli_info_vdb PROPERTIES FIXTURES_REQUIRED cli_modelled_vdb LABELS "io"
        PASS_REGULAR_EXPRESSION "format: +OpenVDB, 3 grids\ngrid color: +vec3s, class unknown, channel red green blue, [0-9]+ active voxels.*\ngrid density: +float, class fog volume, channel opacity.*\ngrid geo: +float, class unknown, channel geo.*metadata: +volart_command = volart model .*small_model.json, object ball\nread: +grid density .*sizes: .*range: +0 \\.\\. 0\\.[0-9]+")
    add_test(NAME cli_generate_procedure COMMAND volart_cli generate
             --procedure "{\"procedure\": \"torus\", \"major\": 10, \"minor\": 3}"
             --size 32 32 16 --origin -16 -16 -8 -o "${PROJECT_BINARY_DIR}/cli-generate-torus.nrrd")
    set_tests_properties(cli_generate_procedure PROPERTIES LABELS "pipeline" ENVIRONMENT "${cli_env}"
        PASS_REGULAR_EXPRESSION "wrote .*cli-generate-torus\\.nrrd")
    add_test(NAME cli_generate_bad_procedure COMMAND volart_cli generate --procedure perlin
             --size 4 4 4 -o "${PROJECT_BINARY_DIR}/cli-generate-bad.nrrd")
    set_tests_properties(cli_generate_bad_procedure PROPERTIES LABELS "error" ENVIRONMENT "${cli_env}"
        PASS_REGULAR_EXPRESSION "volart: error: --procedure: procedure: unknown procedure 'perlin' \\(expected one of: sphere, box")
    add_test(NAME cli_generate_bad_expression COMMAND volart_cli generate --expr "0.5 + 0.25 * sine(x)"
             --size 4 4 4 -o "${PROJECT_BINARY_DIR}/cli-generate-bad.nrrd")
    set_tests_properties(cli_generate_bad_expression PROPERTIES LABELS "error" ENVIRONMENT "${cli_env}"
        PASS_REGULAR_EXPRESSION "volart: error: --expr: col 14: unknown function 'sine'")
endif()
