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

find_package(OpenCL REQUIRED)
find_package(glm CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(ZLIB REQUIRED)
find_package(OpenImageIO CONFIG REQUIRED)
# Debian 12's OpenImageIO config lists /usr/include/opencv4 although OpenCV is no dependency; CMake then
# refuses to generate ("includes non-existent path"). Drop that entry (shared/design/environment.md).
foreach(prop INTERFACE_INCLUDE_DIRECTORIES INTERFACE_SYSTEM_INCLUDE_DIRECTORIES)
    get_target_property(dirs OpenImageIO::OpenImageIO ${prop})
    if(dirs)
        list(FILTER dirs EXCLUDE REGEX "opencv")
        set_target_properties(OpenImageIO::OpenImageIO PROPERTIES ${prop} "${dirs}")
    endif()
endforeach()

# Warnings for our own targets only.
add_library(volart_warnings INTERFACE)
target_compile_options(volart_warnings INTERFACE -Wall -Wextra -Wpedantic -Wno-missing-field-initializers)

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
    host/model/convert.cpp
    host/model/transfer_function.cpp
    host/model/lookup.cpp
    host/model/procedural.cpp
    host/model/probe.cpp
    host/render/camera.cpp
    host/render/image_buffers.cpp
    host/render/raycast.cpp
    host/scene/scene.cpp
)
volart_embed_kernels(TARGET volart
    KERNELS model/convert model/lookup model/procedural model/probe render/raycast
    HEADERS common/volume.clh common/transfer.clh common/random.clh common/shading.clh
)
target_include_directories(volart PUBLIC ${PROJECT_SOURCE_DIR}/include PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(volart
    PUBLIC volart_io glm::glm
    PRIVATE OpenCL::OpenCL OpenImageIO::OpenImageIO nlohmann_json::nlohmann_json volart_warnings)
# The OpenCL C++ bindings warn about their own deprecated 1.x entry points.
target_compile_options(volart PRIVATE -Wno-deprecated-declarations -Wno-ignored-attributes)

add_executable(volart_cli host/cli/main.cpp)
set_target_properties(volart_cli PROPERTIES OUTPUT_NAME volart)
target_include_directories(volart_cli PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(volart_cli PRIVATE volart volart_warnings)

if(VOLART_BUILD_EXAMPLES)
    add_subdirectory(examples)
endif()

if(VOLART_BUILD_TESTS)
    add_subdirectory(tests)
endif()
