# volart_io: host-side volume types and file formats. Needs no OpenCL, so tools and tests that only
# read or write files link this alone.
add_library(volart_io STATIC
    ${PROJECT_SOURCE_DIR}/host/core/error.cpp
    atomic_file.cpp
    file_util.cpp
    host_volume.cpp
    nifti.cpp
    nrrd.cpp
    raw.cpp
    vdb.cpp
)
target_include_directories(volart_io PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                                            $<INSTALL_INTERFACE:include>)
target_link_libraries(volart_io PUBLIC glm::glm
                                PRIVATE ZLIB::ZLIB BZip2::BZip2 NIFTI2::nifti2 OpenVDB::openvdb
                                        $<BUILD_INTERFACE:volart_warnings>)
set_target_properties(volart_io PROPERTIES POSITION_INDEPENDENT_CODE ON)
