add_library(ballistic_staircase
  src/staircase.cpp
  src/interleave.cpp
  src/observer.cpp
  src/state_json.cpp
  src/simulation.cpp
)
add_library(ballistic::staircase ALIAS ballistic_staircase)
target_include_directories(ballistic_staircase PUBLIC include)
# JSON is an implementation detail of the state functions; the public headers use std only.
target_link_libraries(ballistic_staircase PRIVATE nlohmann_json::nlohmann_json)
