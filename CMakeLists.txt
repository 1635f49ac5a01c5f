cmake_minimum_required(VERSION 3.25)
project(ballistic VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# The program lands at build/ballistic, as the README promises.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

option(BALLISTIC_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(BALLISTIC_BENCH "Build the Google Benchmark programs in bench/" ON)

add_compile_options(-Wall -Wextra -Wpedantic)
if(BALLISTIC_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(glm REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# Where tests find the shared reference data: the folder beside the repository.
set(BALLISTIC_SHARED_DIR "${CMAKE_SOURCE_DIR}/../shared" CACHE PATH "Shared reference data (paper tables, CMU clips)")

include(cmake/BallisticModule.cmake)
add_subdirectory(core)
add_subdirectory(stimulus)
add_subdirectory(staircase)
add_subdirectory(analysis)
add_subdirectory(display)
add_subdirectory(logging)
add_subdirectory(experiment)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
if(BALLISTIC_BENCH AND NOT BALLISTIC_SANITIZE)
  add_subdirectory(bench)
endif()
