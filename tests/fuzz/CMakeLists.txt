# libFuzzer targets for the file readers a user's bytes reach (docs/reliability.md): built with
# clang only, with VOLART_FUZZ=ON (the "fuzz" preset), and run by tests/fuzz/run.sh.
foreach(target IN ITEMS fuzz_nrrd fuzz_nifti)
    add_executable(${target} ${target}.cpp)
    target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR})
    target_link_libraries(${target} PRIVATE volart_io)
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
