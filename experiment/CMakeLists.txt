find_package(PkgConfig REQUIRED)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)
find_package(Threads REQUIRED)

# The commit the program was built from, for session manifests.
execute_process(COMMAND git rev-parse HEAD WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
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
    src/design_commands.cpp
    src/design_check.cpp
    src/design_shards.cpp
    src/condition_data.cpp
    src/config.cpp
    src/engine.cpp
    src/participant_texts.cpp
    src/session.cpp
    src/simulated.cpp
    src/report.cpp
    src/report_plots.cpp
    src/report_sessions.cpp
    src/report_tables.cpp
    src/drawing.cpp
    src/plugin.cpp
    src/server_commands.cpp
  PUBLIC ballistic::core ballistic::stimulus ballistic::staircase ballistic::analysis ballistic::logging
         CLI11::CLI11 nlohmann_json::nlohmann_json
  PRIVATE PkgConfig::TOMLPP Threads::Threads ${CMAKE_DL_LIBS})

# Everything the program draws with (display, OpenImageIO, GLFW, OpenGL), as a library that
# drawing() loads on first use: the commands that draw nothing do not load it. It lands beside
# the program, where drawing() looks first. Only its entry point is exported.
add_library(ballistic_drawing MODULE src/drawing_library.cpp src/human.cpp)
target_include_directories(ballistic_drawing PRIVATE include)
target_link_libraries(ballistic_drawing PRIVATE ballistic::display ballistic::analysis_png ballistic::staircase
                      ballistic::logging nlohmann_json::nlohmann_json CLI11::CLI11 glfw)
set_target_properties(ballistic_drawing PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}
                      CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_link_options(ballistic_drawing PRIVATE -Wl,--no-undefined -Wl,--exclude-libs,ALL)
target_compile_definitions(ballistic_experiment PRIVATE
  BALLISTIC_VERSION="${PROJECT_VERSION}" BALLISTIC_GIT_COMMIT="${BALLISTIC_GIT_COMMIT}")

add_executable(ballistic src/main.cpp)
find_package(glog REQUIRED)
target_link_libraries(ballistic PRIVATE ballistic::experiment glog::glog)
add_dependencies(ballistic ballistic_drawing)
target_compile_definitions(ballistic PRIVATE BALLISTIC_VERSION_STRING="${PROJECT_VERSION}")
