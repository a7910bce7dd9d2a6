# libFuzzer targets for the parsers a user's bytes reach (docs/reliability.md): built with clang
# only, with VOLART_FUZZ=ON (the "fuzz" preset), and run by tests/fuzz/run.sh. The file readers
# need volart_io alone; the scene, expression and image targets the library (the image module
# comes with it).
foreach(target IN ITEMS fuzz_nrrd fuzz_nifti fuzz_vdb fuzz_scene fuzz_expression fuzz_image)
    add_executable(${target} ${target}.cpp)
    target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR})
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
target_link_libraries(fuzz_nrrd PRIVATE volart_io)
target_link_libraries(fuzz_nifti PRIVATE volart_io)
target_link_libraries(fuzz_vdb PRIVATE volart_io)
target_link_libraries(fuzz_scene PRIVATE volart)
target_link_libraries(fuzz_expression PRIVATE volart)
target_link_libraries(fuzz_image PRIVATE volart)
