# test_io: the volume types and file formats (volart_io), including cross-checks against Teem's unu.
find_program(TEEM_UNU NAMES teem-unu unu REQUIRED)

add_executable(test_io
    test_host_volume.cpp
    test_nrrd.cpp
    test_nrrd_channels.cpp
    test_teem.cpp
)
target_include_directories(test_io PRIVATE
    ${PROJECT_SOURCE_DIR}/tests/support
    ${PROJECT_SOURCE_DIR}/host/io  # internal headers under test (atomic_file.hpp)
)
target_compile_definitions(test_io PRIVATE
    VOLART_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
    VOLART_TEEM_UNU="${TEEM_UNU}"
)
target_link_libraries(test_io PRIVATE volart_io volart_test_main Catch2::Catch2 BZip2::BZip2
                                      volart_warnings)
# [error] cases get the label "error", [slow] ones "slow", the rest "io" (tests/CMakeLists.txt).
volart_discover_tests(test_io io)
