# The participant client's C++ compiled to WebAssembly with Debian's emscripten 3.1.6, from the
# same module folders as the native program (scripts/build-web.sh configures it with emcmake).
# First step (issue 32): core and stimulus, and a check that the appendix routines give the same
# motion in the browser's engine as natively.
cmake_minimum_required(VERSION 3.25)
project(ballistic_web LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
get_filename_component(BALLISTIC_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/.. ABSOLUTE)

# GLM is header-only: Debian's headers, reached through a folder of their own so that the rest
# of the host's /usr/include stays out of the emscripten build.
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/glm-include)
file(CREATE_LINK /usr/include/glm ${CMAKE_BINARY_DIR}/glm-include/glm SYMBOLIC)
add_library(glm_headers INTERFACE)
target_include_directories(glm_headers SYSTEM INTERFACE ${CMAKE_BINARY_DIR}/glm-include)
add_library(glm::glm ALIAS glm_headers)

include(${BALLISTIC_ROOT}/cmake/BallisticModule.cmake)
add_subdirectory(${BALLISTIC_ROOT}/core core)
add_subdirectory(${BALLISTIC_ROOT}/stimulus stimulus)

# Prints the motion of one trial (a built-in jump with an error) as text, one value a line, for
# web_stimulus_test.py to compare with the native program's.
add_executable(stimulus_check stimulus_check.cpp)
target_link_libraries(stimulus_check PRIVATE ballistic::stimulus)
target_link_options(stimulus_check PRIVATE -sENVIRONMENT=node)
