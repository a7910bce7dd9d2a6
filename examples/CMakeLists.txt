# Usage examples and benchmarks, built by default. Each benchmark has a tiny CTest smoke run
# (label "benchmark") so that it cannot rot.
set(default_ct "${PROJECT_SOURCE_DIR}/data/cthead.nrrd")

add_executable(minimal_render minimal_render.cpp)
target_link_libraries(minimal_render PRIVATE volart volart_warnings)
target_compile_definitions(minimal_render PRIVATE VOLART_DEFAULT_CT="${default_ct}")

add_executable(cvg_spheres cvg_spheres.cpp)
target_link_libraries(cvg_spheres PRIVATE volart volart_warnings)

add_executable(bench_render bench_render.cpp)
target_include_directories(bench_render PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(bench_render PRIVATE volart volart_warnings)
target_compile_definitions(bench_render PRIVATE VOLART_DEFAULT_CT="${default_ct}")

add_executable(bench_distance bench_distance.cpp)
target_include_directories(bench_distance PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(bench_distance PRIVATE volart volart_warnings)

add_executable(bench_noise bench_noise.cpp)
target_include_directories(bench_noise PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(bench_noise PRIVATE volart volart_warnings)

if(VOLART_BUILD_TESTS)
    set(env "POCL_CACHE_DIR=${PROJECT_BINARY_DIR}/pocl-cache")
    add_test(NAME minimal_render_smoke
             COMMAND minimal_render "${default_ct}" "${CMAKE_CURRENT_BINARY_DIR}/minimal.png")
    add_test(NAME cvg_spheres_smoke COMMAND cvg_spheres "${CMAKE_CURRENT_BINARY_DIR}/cvg_")
    add_test(NAME bench_render_smoke
             COMMAND bench_render --width 48 --height 32 --iters 1 --warmup 0)
    add_test(NAME bench_distance_smoke
             COMMAND bench_distance --size 24 --iters 1 --warmup 0 --mode surface --signed 1)
    set_tests_properties(minimal_render_smoke cvg_spheres_smoke bench_render_smoke
                         bench_distance_smoke PROPERTIES
                         LABELS benchmark ENVIRONMENT "${env}")
endif()

if(VOLART_BUILD_TESTS)
    add_test(NAME bench_noise_smoke COMMAND bench_noise --size 20 --iters 1 --warmup 0)
    set_tests_properties(bench_noise_smoke PROPERTIES LABELS benchmark
                         ENVIRONMENT "POCL_CACHE_DIR=${PROJECT_BINARY_DIR}/pocl-cache")
endif()

add_executable(bench_image bench_image.cpp)
target_include_directories(bench_image PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(bench_image PRIVATE volart volart_warnings OpenCL::OpenCL)
target_compile_options(bench_image PRIVATE -Wno-deprecated-declarations -Wno-ignored-attributes)
target_compile_definitions(bench_image PRIVATE VOLART_DEFAULT_CT="${default_ct}")

add_executable(bench_model bench_model.cpp)
target_include_directories(bench_model PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(bench_model PRIVATE volart volart_warnings OpenCL::OpenCL)
target_compile_options(bench_model PRIVATE -Wno-deprecated-declarations -Wno-ignored-attributes)
if(VOLART_BUILD_TESTS)
    add_test(NAME bench_image_smoke COMMAND bench_image --size 33 --iters 1 --warmup 0 --render_size 40)
    set_tests_properties(bench_image_smoke PROPERTIES LABELS benchmark ENVIRONMENT "${env}")
    add_test(NAME bench_model_smoke COMMAND bench_model --size 20 --iters 1 --warmup 0)
    set_tests_properties(bench_model_smoke PROPERTIES LABELS benchmark
                         ENVIRONMENT "POCL_CACHE_DIR=${PROJECT_BINARY_DIR}/pocl-cache")
endif()
