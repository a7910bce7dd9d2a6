# Finds libnifti2, the NIfTI-1/NIfTI-2 C library (Debian: libnifti2-dev), and defines the imported
# target NIFTI2::nifti2. A find module, because Debian 12's own NIFTIConfig.cmake is unusable: it
# names /usr/lib/libznz.so.3.0.0 and the like, but the package installs under
# /usr/lib/<multiarch>, so find_package(NIFTI CONFIG) stops with "references the file ... but this
# file does not exist". Installed with volart's package, which finds it the same way.
include(FindPackageHandleStandardArgs)
find_path(NIFTI2_INCLUDE_DIR nifti2_io.h PATH_SUFFIXES nifti)
find_library(NIFTI2_LIBRARY NAMES nifti2)
find_package_handle_standard_args(NIFTI2 REQUIRED_VARS NIFTI2_LIBRARY NIFTI2_INCLUDE_DIR)
mark_as_advanced(NIFTI2_INCLUDE_DIR NIFTI2_LIBRARY)
if(NIFTI2_FOUND AND NOT TARGET NIFTI2::nifti2)
    add_library(NIFTI2::nifti2 UNKNOWN IMPORTED)
    set_target_properties(NIFTI2::nifti2 PROPERTIES
        IMPORTED_LOCATION "${NIFTI2_LIBRARY}"
        INTERFACE_INCLUDE_DIRECTORIES "${NIFTI2_INCLUDE_DIR}")
endif()
