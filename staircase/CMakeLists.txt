# JSON is an implementation detail of the state functions; the public headers use std only.
ballistic_add_module(staircase
  SOURCES
    src/staircase.cpp
    src/interleave.cpp
    src/observer.cpp
    src/state_json.cpp
    src/simulation.cpp
  PUBLIC ballistic::core
  PRIVATE nlohmann_json::nlohmann_json)
