# Finds OpenVDB (Debian: libopenvdb-dev) and defines the imported target OpenVDB::openvdb with what
# its headers need: TBB (TBB::tbb), Imath (Imath::Imath, for half) and Boost's headers
# (Boost::headers). A find module, because Debian 12's own FindOpenVDB.cmake (in
# /usr/lib/<multiarch>/cmake/OpenVDB, not on CMake's default module path) also requires
# find_package(Boost COMPONENTS iostreams), whose CMake files come with libboost-iostreams-dev,
# which libopenvdb-dev does not depend on: there it stops with "Could not find a package
# configuration file provided by boost_iostreams". The shared libopenvdb links its own Boost
# iostreams, Blosc and zlib. Installed with volart's package, which finds OpenVDB the same way.
include(FindPackageHandleStandardArgs)
find_path(OpenVDB_INCLUDE_DIR openvdb/openvdb.h)
find_library(OpenVDB_LIBRARY NAMES openvdb)
find_package(TBB CONFIG QUIET)
find_package(Imath CONFIG QUIET)
find_package(Boost CONFIG QUIET)
find_package_handle_standard_args(OpenVDB
    REQUIRED_VARS OpenVDB_LIBRARY OpenVDB_INCLUDE_DIR TBB_FOUND Imath_FOUND Boost_FOUND)
mark_as_advanced(OpenVDB_INCLUDE_DIR OpenVDB_LIBRARY)
if(OpenVDB_FOUND AND NOT TARGET OpenVDB::openvdb)
    add_library(OpenVDB::openvdb UNKNOWN IMPORTED)
    set_target_properties(OpenVDB::openvdb PROPERTIES
        IMPORTED_LOCATION "${OpenVDB_LIBRARY}"
        INTERFACE_INCLUDE_DIRECTORIES "${OpenVDB_INCLUDE_DIR}"
        INTERFACE_LINK_LIBRARIES "TBB::tbb;Imath::Imath;Boost::headers")
endif()
