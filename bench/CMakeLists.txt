find_package(benchmark REQUIRED)
add_executable(bench_stimulus bench_stimulus.cpp)
target_link_libraries(bench_stimulus PRIVATE ballistic::stimulus benchmark::benchmark)
target_compile_definitions(bench_stimulus PRIVATE BALLISTIC_SHARED_DIR="${BALLISTIC_SHARED_DIR}")

add_executable(bench_staircase bench_staircase.cpp)
target_link_libraries(bench_staircase PRIVATE ballistic::staircase benchmark::benchmark)

add_executable(bench_analysis bench_analysis.cpp)
target_link_libraries(bench_analysis PRIVATE ballistic::analysis ballistic::stimulus benchmark::benchmark)
target_compile_definitions(bench_analysis PRIVATE BALLISTIC_SHARED_DIR="${BALLISTIC_SHARED_DIR}")

add_executable(bench_display bench_display.cpp)
target_link_libraries(bench_display PRIVATE ballistic::display benchmark::benchmark)

add_executable(quest_vs_levitt quest_vs_levitt.cpp)
target_link_libraries(quest_vs_levitt PRIVATE ballistic::staircase ballistic::analysis)
