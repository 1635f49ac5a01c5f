# The participant client's C++ compiled to WebAssembly with Debian's emscripten 3.1.6, from the
# same module folders as the native program (scripts/build-web.sh configures it with emcmake).
# core, stimulus and display's window, renderer and pacing; the participant's client
# (ballistic_client.js and .wasm, with client.html, in client/); and stimulus_check, which shows
# that the appendix routines give the same motion in the browser's engine as natively.
cmake_minimum_required(VERSION 3.25)
project(ballistic_web LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
# The modules report bad input by exceptions: emscripten catches them only when told to.
add_compile_options(-fexceptions)
add_link_options(-fexceptions)
get_filename_component(BALLISTIC_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/.. ABSOLUTE)

# GLM and nlohmann-json are header-only: Debian's headers, each reached through a folder of its
# own so that the rest of the host's /usr/include stays out of the emscripten build.
foreach(lib glm nlohmann eigen3)
  file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/${lib}-include)
  file(CREATE_LINK /usr/include/${lib} ${CMAKE_BINARY_DIR}/${lib}-include/${lib} SYMBOLIC)
  add_library(${lib}_headers INTERFACE)
  target_include_directories(${lib}_headers SYSTEM INTERFACE ${CMAKE_BINARY_DIR}/${lib}-include)
endforeach()
add_library(glm::glm ALIAS glm_headers)
add_library(nlohmann_json::nlohmann_json ALIAS nlohmann_headers)
# Eigen (header-only too) as staircase/ finds it, and no threads: the page's program runs on the
# browser's main thread.
file(WRITE ${CMAKE_BINARY_DIR}/eigen3-config/Eigen3Config.cmake
     "add_library(Eigen3::Eigen INTERFACE IMPORTED)\nset_target_properties(Eigen3::Eigen PROPERTIES INTERFACE_INCLUDE_DIRECTORIES ${CMAKE_BINARY_DIR}/eigen3-include/eigen3)\n")
set(Eigen3_DIR ${CMAKE_BINARY_DIR}/eigen3-config CACHE PATH "" FORCE)
file(WRITE ${CMAKE_BINARY_DIR}/find-modules/FindThreads.cmake "add_library(Threads::Threads INTERFACE IMPORTED)\nset(Threads_FOUND TRUE)\n")
list(PREPEND CMAKE_MODULE_PATH ${CMAKE_BINARY_DIR}/find-modules)

include(${BALLISTIC_ROOT}/cmake/BallisticModule.cmake)
add_subdirectory(${BALLISTIC_ROOT}/core core)
add_subdirectory(${BALLISTIC_ROOT}/stimulus stimulus)
add_subdirectory(${BALLISTIC_ROOT}/staircase staircase)
add_subdirectory(${BALLISTIC_ROOT}/display display)

# The participant's client: what `ballistic serve --client DIR` serves, all in DIR = client/.
add_executable(ballistic_client client.cpp)
target_link_libraries(ballistic_client PRIVATE ballistic::display ballistic::staircase nlohmann_json::nlohmann_json)
set_target_properties(ballistic_client PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/client)
target_link_options(ballistic_client PRIVATE -sENVIRONMENT=web -sALLOW_MEMORY_GROWTH=1 -sEXIT_RUNTIME=0
                    -sEXPORTED_RUNTIME_METHODS=ccall,UTF8ToString)
configure_file(client.html ${CMAKE_BINARY_DIR}/client/client.html COPYONLY)

# Prints the motion of one trial (a built-in jump with an error) as text, one value a line, for
# web_stimulus_test.py to compare with the native program's.
add_executable(stimulus_check stimulus_check.cpp)
target_link_libraries(stimulus_check PRIVATE ballistic::stimulus)
target_link_options(stimulus_check PRIVATE -sENVIRONMENT=node)
