# An outside project, as a user writes one: examples/minimal_render.cpp built against an installed
# volart through its CMake package (tests/package/build_outside.sh installs and builds it).
cmake_minimum_required(VERSION 3.20)
project(volart_outside LANGUAGES CXX)

find_package(volart 0.1 CONFIG REQUIRED)

add_executable(minimal_render ${MINIMAL_RENDER_SOURCE})
target_compile_features(minimal_render PRIVATE cxx_std_20)
target_compile_definitions(minimal_render PRIVATE VOLART_DEFAULT_CT="${VOLART_DEFAULT_CT}")
target_link_libraries(minimal_render PRIVATE volart::volart)
