add_library(ballistic_experiment
  src/motion_commands.cpp
  src/output_file.cpp
  src/staircase_commands.cpp
  src/analysis_commands.cpp
  src/display_commands.cpp
)
add_library(ballistic::experiment ALIAS ballistic_experiment)
target_include_directories(ballistic_experiment PUBLIC include)
target_link_libraries(ballistic_experiment PUBLIC ballistic::stimulus ballistic::staircase ballistic::analysis ballistic::display CLI11::CLI11 nlohmann_json::nlohmann_json)


add_executable(ballistic src/main.cpp)
target_link_libraries(ballistic PRIVATE ballistic::experiment)
target_compile_definitions(ballistic PRIVATE BALLISTIC_VERSION_STRING="${PROJECT_VERSION}")
