find_package(Eigen3 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)
# JSON is an implementation detail of the state functions; the public headers use std only.
ballistic_add_module(staircase
  SOURCES
    src/staircase.cpp
    src/interleave.cpp
    src/controller.cpp
    src/quest_plus.cpp
    src/observer.cpp
    src/state_json.cpp
    src/simulation.cpp
  PUBLIC ballistic::core
  PRIVATE nlohmann_json::nlohmann_json Eigen3::Eigen Threads::Threads)
