find_package(PkgConfig REQUIRED)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)
find_package(Threads REQUIRED)

# The commit the program was built from, for session manifests.
execute_process(COMMAND git rev-parse HEAD WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                OUTPUT_VARIABLE BALLISTIC_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT BALLISTIC_GIT_COMMIT)
  set(BALLISTIC_GIT_COMMIT "unknown")
endif()

ballistic_add_module(experiment
  SOURCES
    src/motion_commands.cpp
    src/staircase_commands.cpp
    src/analysis_commands.cpp
    src/display_commands.cpp
    src/study_commands.cpp
    src/config.cpp
    src/session.cpp
    src/simulated.cpp
    src/human.cpp
    src/report.cpp
  PUBLIC ballistic::core ballistic::stimulus ballistic::staircase ballistic::analysis ballistic::display ballistic::logging
         CLI11::CLI11 nlohmann_json::nlohmann_json
  PRIVATE PkgConfig::TOMLPP glfw Threads::Threads)
target_compile_definitions(ballistic_experiment PRIVATE
  BALLISTIC_VERSION="${PROJECT_VERSION}" BALLISTIC_GIT_COMMIT="${BALLISTIC_GIT_COMMIT}")

add_executable(ballistic src/main.cpp)
find_package(glog REQUIRED)
target_link_libraries(ballistic PRIVATE ballistic::experiment glog::glog)
target_compile_definitions(ballistic PRIVATE BALLISTIC_VERSION_STRING="${PROJECT_VERSION}")
