find_package(GTest REQUIRED)
include(GoogleTest)
if(BALLISTIC_SANITIZE)
  add_compile_definitions(BALLISTIC_SANITIZED=1)
endif()
# Suites that open an OpenGL context: Mesa's driver is unloaded at exit, so LeakSanitizer cannot
# name (or suppress) what it keeps; leak checks stay on for every other suite.
set(GL_SUITE_ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")

add_executable(stimulus_tests
  stimulus/bvh_test.cpp
  stimulus/kinematics_test.cpp
  stimulus/flight_test.cpp
  stimulus/appendix_test.cpp
  stimulus/perturb_test.cpp
  stimulus/synthetic_test.cpp
  stimulus/align_resample_test.cpp
)
target_link_libraries(stimulus_tests PRIVATE ballistic::stimulus GTest::gtest_main)
target_include_directories(stimulus_tests PRIVATE .)
target_compile_definitions(stimulus_tests PRIVATE
  BALLISTIC_SHARED_DIR="${BALLISTIC_SHARED_DIR}"
  BALLISTIC_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
gtest_discover_tests(stimulus_tests DISCOVERY_TIMEOUT 60)

add_executable(staircase_tests
  staircase/staircase_test.cpp
  staircase/convergence_test.cpp
  staircase/state_test.cpp
  staircase/observer_test.cpp
)
target_link_libraries(staircase_tests PRIVATE ballistic::staircase GTest::gtest_main)
target_include_directories(staircase_tests PRIVATE .)
target_compile_definitions(staircase_tests PRIVATE
  BALLISTIC_SHARED_DIR="${BALLISTIC_SHARED_DIR}"
  BALLISTIC_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
gtest_discover_tests(staircase_tests DISCOVERY_TIMEOUT 60)

add_executable(analysis_tests
  analysis/fit_test.cpp
  analysis/detection_metric_test.cpp
)
target_link_libraries(analysis_tests PRIVATE ballistic::analysis GTest::gtest_main)
target_include_directories(analysis_tests PRIVATE .)
target_compile_definitions(analysis_tests PRIVATE
  BALLISTIC_SHARED_DIR="${BALLISTIC_SHARED_DIR}"
  BALLISTIC_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
gtest_discover_tests(analysis_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)

add_executable(cli_tests cli/cli_test.cpp)
target_link_libraries(cli_tests PRIVATE GTest::gtest_main nlohmann_json::nlohmann_json)
target_include_directories(cli_tests PRIVATE .)
target_compile_definitions(cli_tests PRIVATE
  BALLISTIC_EXE="$<TARGET_FILE:ballistic>"
  BALLISTIC_SHARED_DIR="${BALLISTIC_SHARED_DIR}"
  BALLISTIC_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
add_dependencies(cli_tests ballistic)
gtest_discover_tests(cli_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "${GL_SUITE_ENVIRONMENT}")

# Display tests need a display: scripts/test.sh runs CTest under xvfb-run.
add_executable(display_tests display/display_test.cpp)
target_link_libraries(display_tests PRIVATE ballistic::display GTest::gtest_main)
target_include_directories(display_tests PRIVATE .)
# Serial: the pacing test measures real time and must not share the cores.
gtest_discover_tests(display_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE ENVIRONMENT "${GL_SUITE_ENVIRONMENT}")

add_executable(study_tests experiment/study_test.cpp)
target_link_libraries(study_tests PRIVATE GTest::gtest_main nlohmann_json::nlohmann_json)
target_include_directories(study_tests PRIVATE . cli)
target_compile_definitions(study_tests PRIVATE
  BALLISTIC_EXE="$<TARGET_FILE:ballistic>"
  BALLISTIC_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  BALLISTIC_SHARED_DIR="${BALLISTIC_SHARED_DIR}"
  BALLISTIC_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
add_dependencies(study_tests ballistic)
gtest_discover_tests(study_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900 RUN_SERIAL TRUE ENVIRONMENT "${GL_SUITE_ENVIRONMENT}")
