# A project that uses an installed ballistic: configure with
#   cmake -S examples/consumer -B build-consumer -DCMAKE_PREFIX_PATH=<ballistic's install prefix>
cmake_minimum_required(VERSION 3.25)
project(ballistic_consumer LANGUAGES CXX)

find_package(ballistic 0.1 CONFIG REQUIRED)

add_executable(staircase_and_fit main.cpp)
target_link_libraries(staircase_and_fit PRIVATE ballistic::staircase ballistic::analysis)
