# test_io: the volume types and file formats (volart_io), including cross-checks against Teem's unu,
# for NIfTI nibabel, and for OpenVDB python3-openvdb.
find_program(TEEM_UNU NAMES teem-unu unu REQUIRED)
# Debian's python3, where python3-nibabel and python3-openvdb install (a python3 earlier on PATH, pyenv's say, lacks
# it); set VOLART_PYTHON3 to use another one.
find_program(VOLART_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)

add_executable(test_io
    test_host_volume.cpp
    test_nifti.cpp
    test_nrrd.cpp
    test_nrrd_channels.cpp
    test_teem.cpp
    test_vdb.cpp
)
target_include_directories(test_io PRIVATE
    ${PROJECT_SOURCE_DIR}/tests/support
    ${PROJECT_SOURCE_DIR}/host/io  # internal headers under test (atomic_file.hpp)
)
target_compile_definitions(test_io PRIVATE
    VOLART_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
    VOLART_TEEM_UNU="${TEEM_UNU}"
    VOLART_PYTHON3="${VOLART_PYTHON3}"
    VOLART_NIFTI_CASES="${CMAKE_CURRENT_SOURCE_DIR}/nifti_cases.py"
    VOLART_VDB_CASES="${CMAKE_CURRENT_SOURCE_DIR}/vdb_cases.py"
)
target_link_libraries(test_io PRIVATE volart_io volart_test_main Catch2::Catch2 BZip2::BZip2
                                      NIFTI2::nifti2 ZLIB::ZLIB volart_warnings)
# [error] cases get the label "error", [slow] ones "slow", the rest "io" (tests/CMakeLists.txt).
volart_discover_tests(test_io io)
