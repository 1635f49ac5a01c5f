find_package(GTest REQUIRED)
include(GoogleTest)
if(BALLISTIC_SANITIZE)
  add_compile_definitions(BALLISTIC_SANITIZED=1)
endif()

# ballistic_test_suite(NAME SOURCES ... LIBS ... [PROGRAM] [GL] [SERIAL])
#   One GoogleTest executable run by CTest. PROGRAM: the tests run the ballistic program.
#   GL: the suite opens an OpenGL context; Mesa's driver is unloaded at exit, so LeakSanitizer
#   cannot name (or suppress) what it keeps, and leak checks are off for it alone.
#   SERIAL: it measures real time and must not share the cores.
function(ballistic_test_suite name)
  cmake_parse_arguments(ARG "PROGRAM;GL;SERIAL" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main)
  target_include_directories(${name} PRIVATE . cli)
  target_compile_definitions(${name} PRIVATE
    BALLISTIC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    BALLISTIC_SHARED_DIR="${BALLISTIC_SHARED_DIR}"
    BALLISTIC_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
  if(ARG_PROGRAM)
    target_compile_definitions(${name} PRIVATE BALLISTIC_EXE="$<TARGET_FILE:ballistic>")
    add_dependencies(${name} ballistic)
  endif()
  set(properties TIMEOUT 900)
  if(ARG_GL)
    list(APPEND properties ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")
  endif()
  if(ARG_SERIAL)
    list(APPEND properties RUN_SERIAL TRUE)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ${properties})
endfunction()

ballistic_test_suite(core_tests LIBS ballistic::core SOURCES core/core_test.cpp core/numbers_test.cpp)
# The same number tests against the fallback the web build uses (strtod, %.17g), built here.
ballistic_test_suite(numbers_fallback_tests SOURCES core/numbers_test.cpp ${PROJECT_SOURCE_DIR}/core/src/numbers.cpp)
target_include_directories(numbers_fallback_tests PRIVATE ${PROJECT_SOURCE_DIR}/core/include)
target_compile_definitions(numbers_fallback_tests PRIVATE BALLISTIC_NUMBERS_FALLBACK=1)
ballistic_test_suite(stimulus_tests LIBS ballistic::stimulus SOURCES
  stimulus/bvh_test.cpp stimulus/kinematics_test.cpp stimulus/flight_test.cpp stimulus/appendix_test.cpp
  stimulus/perturb_test.cpp stimulus/synthetic_test.cpp stimulus/align_resample_test.cpp)
ballistic_test_suite(staircase_tests LIBS ballistic::staircase ballistic::analysis SOURCES
  staircase/staircase_test.cpp staircase/convergence_test.cpp staircase/state_test.cpp staircase/observer_test.cpp
  staircase/quest_plus_test.cpp staircase/quest_plus_convergence_test.cpp)
target_include_directories(staircase_tests PRIVATE ../bench)  # adaptive_scenarios.h, shared with bench/quest_vs_levitt
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(Ceres REQUIRED)
ballistic_test_suite(analysis_tests LIBS ballistic::analysis Eigen3::Eigen Ceres::ceres SOURCES
  analysis/fit_test.cpp analysis/group_test.cpp analysis/detection_metric_test.cpp analysis/summaries_test.cpp
  analysis/allocation_test.cpp analysis/newton_test.cpp)
target_include_directories(analysis_tests PRIVATE ${PROJECT_SOURCE_DIR}/analysis/src)  # reference_fits.h and the minimisers
find_package(PkgConfig REQUIRED)
pkg_check_modules(TEST_OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
ballistic_test_suite(plot_tests LIBS ballistic::analysis_png PkgConfig::TEST_OIIO SOURCES analysis/plot_png_test.cpp)
ballistic_test_suite(logging_tests LIBS ballistic::logging nlohmann_json::nlohmann_json SOURCES logging/log_test.cpp)
ballistic_test_suite(reader_tests LIBS ballistic::experiment SOURCES readers/reader_regression_test.cpp)
# Display tests need a display: scripts/test.sh runs CTest under xvfb-run.
ballistic_test_suite(display_tests LIBS ballistic::display PkgConfig::EPOXY SOURCES display/display_test.cpp display/pacing_test.cpp GL SERIAL)
# The GL-object tests reach the display module's private helpers.
target_include_directories(display_tests PRIVATE ${PROJECT_SOURCE_DIR}/display/src)
ballistic_test_suite(cli_tests LIBS nlohmann_json::nlohmann_json SOURCES cli/cli_test.cpp PROGRAM GL)
ballistic_test_suite(session_tests LIBS ballistic::experiment SOURCES experiment/session_test.cpp)
ballistic_test_suite(study_tests LIBS nlohmann_json::nlohmann_json SOURCES experiment/study_test.cpp experiment/nothing_silent_test.cpp experiment/comparison_test.cpp experiment/design_shards_test.cpp PROGRAM GL SERIAL)

# The module layout of DESIGN.md: who may include whom, umbrella headers, function lengths.
foreach(check dependencies umbrellas functions)
  add_test(NAME Layout.${check} COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/layout/layout_test.py ${PROJECT_SOURCE_DIR} ${check})
endforeach()
ballistic_test_suite(umbrella_tests LIBS ballistic::experiment ballistic::server ballistic::display ballistic::analysis_png SOURCES layout/umbrella_test.cpp)

# The program starts without its drawing library (OpenImageIO, GLFW, OpenGL are loaded on use).
add_test(NAME Startup.CommandsThatDrawNothingRunWithoutTheDrawingLibrary
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/without_drawing_test.sh $<TARGET_FILE:ballistic>)

# Every screen a participant meets, as PNGs, through scripts/participant-screens.sh.
add_test(NAME Screens.EveryParticipantScreenAsAPng
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/participant_screens_test.py ${PROJECT_SOURCE_DIR})
set_tests_properties(Screens.EveryParticipantScreenAsAPng PROPERTIES
                     ENVIRONMENT "BALLISTIC_EXE=$<TARGET_FILE:ballistic>;ASAN_OPTIONS=detect_leaks=0")

# A person's sessions driven by xdotool: answer schemes, keys, pauses, quitting, a destroyed window.
add_test(NAME Human.SessionKeysEndInTheLog
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/human_session_test.py ${PROJECT_SOURCE_DIR})
set_tests_properties(Human.SessionKeysEndInTheLog PROPERTIES RUN_SERIAL TRUE TIMEOUT 900
                     ENVIRONMENT "BALLISTIC_EXE=$<TARGET_FILE:ballistic>;ASAN_OPTIONS=detect_leaks=0")

# The installed package: cmake --install into a temporary prefix, examples/consumer built against
# it with find_package alone, pkg-config, the installed program. Not in the sanitizer build (its
# libraries would need the sanitizers in every consumer).
if(NOT BALLISTIC_SANITIZE)
  add_test(NAME Install.ConsumerBuildsAgainstTheInstalledPackage
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/consumer_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  # The Python module with Debian's interpreter and pytest, from the build tree.
  add_test(NAME Python.Module COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(Python.Module PROPERTIES
                       ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;BALLISTIC_EXE=$<TARGET_FILE:ballistic>")
endif()

# The study server's API over a real database: SQLite here, PostgreSQL in a throwaway cluster
# (scripts/with-postgres.sh). The PostgreSQL half fails, never skips, without its database.
add_executable(server_tests server/service_test.cpp)
target_link_libraries(server_tests PRIVATE ballistic::server nlohmann_json::nlohmann_json GTest::gtest_main)
target_include_directories(server_tests PRIVATE .)
target_compile_definitions(server_tests PRIVATE BALLISTIC_SHARED_DIR="${BALLISTIC_SHARED_DIR}" BALLISTIC_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
add_test(NAME Server.ApiOnSqlite COMMAND server_tests --gtest_filter=Sqlite/*)
add_test(NAME Server.ApiOnPostgres COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/with-postgres.sh $<TARGET_FILE:server_tests> --gtest_filter=Postgres/*)

# A whole study over HTTP with the server killed under it: SQLite, and PostgreSQL with two server
# processes. The sanitizer build runs 20 participants instead of 200 (it is about 5 times slower).
if(BALLISTIC_SANITIZE)
  set(http_participants 20)
else()
  set(http_participants 200)
endif()
add_test(NAME Server.StudyOverHttpOnSqlite
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/server/study_over_http_test.py ${PROJECT_SOURCE_DIR} sqlite ${http_participants})
add_test(NAME Server.StudyOverHttpOnPostgresWithTwoServers
         COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/with-postgres.sh /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/server/study_over_http_test.py
                 ${PROJECT_SOURCE_DIR} postgres ${http_participants})
set_tests_properties(Server.StudyOverHttpOnSqlite Server.StudyOverHttpOnPostgresWithTwoServers PROPERTIES
                     TIMEOUT 900 ENVIRONMENT "BALLISTIC_EXE=$<TARGET_FILE:ballistic>")

# The participant client's C++ in WebAssembly (web/, built by scripts/build-web.sh before the
# tests) gives the native motion: the same stimulus_check built here and there.
set(BALLISTIC_WEB_BUILD "${PROJECT_SOURCE_DIR}/build-web" CACHE PATH "The emscripten build of web/ (scripts/build-web.sh)")
add_executable(stimulus_check ${PROJECT_SOURCE_DIR}/web/stimulus_check.cpp)
target_link_libraries(stimulus_check PRIVATE ballistic::stimulus)
add_test(NAME Web.StimulusMatchesNative
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/web/web_stimulus_test.py $<TARGET_FILE:stimulus_check>
                 ${BALLISTIC_WEB_BUILD}/stimulus_check.js)

# The participant's page (the web build's client/) in headless Chromium against `serve`.
foreach(case IN ITEMS "still;PageDrawsTheLabsFrameAndDownloadsLittle" "simulated;FourSimulatedParticipantsInWindowsAtOnceAreSimulates"
                      "stall;AStalledMainLoopIsCountedInTheTrialsRecord" "keys;KeysThroughEveryScreenAndAClosedTabLoseNothing")
  list(GET case 0 test)
  list(GET case 1 name)
  add_test(NAME Web.${name}
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/web/page_test.py ${test} ${BALLISTIC_WEB_BUILD}/client
                   ${CMAKE_CURRENT_BINARY_DIR}/web-work/${test})
  set_tests_properties(Web.${name} PROPERTIES TIMEOUT 1500 ENVIRONMENT "BALLISTIC_EXE=$<TARGET_FILE:ballistic>")
endforeach()
