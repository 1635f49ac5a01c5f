# libFuzzer harnesses, one per reader: configure a separate build with Debian's clang,
#   cmake -S . -B build-fuzz -DBALLISTIC_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++
# (scripts/fuzz.sh does, and runs them). Everything is compiled with
# -fsanitize=fuzzer-no-link,address,undefined; the config harness compiles the config reader
# and toml++ (header-only) itself, so that the TOML parser is instrumented too.
foreach(name bvh config log_line manifest fit_tsv metric_tsv request)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
endforeach()
target_link_libraries(fuzz_bvh PRIVATE ballistic::stimulus)
target_link_libraries(fuzz_log_line PRIVATE ballistic::logging)
target_link_libraries(fuzz_manifest PRIVATE ballistic::logging)
target_link_libraries(fuzz_fit_tsv PRIVATE ballistic::analysis)
target_link_libraries(fuzz_metric_tsv PRIVATE ballistic::analysis)
target_sources(fuzz_config PRIVATE ${PROJECT_SOURCE_DIR}/experiment/src/config.cpp ${PROJECT_SOURCE_DIR}/experiment/src/participant_texts.cpp)
target_include_directories(fuzz_config PRIVATE ${PROJECT_SOURCE_DIR}/experiment/include)
target_compile_definitions(fuzz_config PRIVATE TOML_HEADER_ONLY=1)
target_link_libraries(fuzz_config PRIVATE ballistic::stimulus ballistic::staircase ballistic::logging)
# The request harness compiles the server's body reader alone (it needs only logging and nlohmann-json).
target_sources(fuzz_request PRIVATE ${PROJECT_SOURCE_DIR}/server/src/wire.cpp)
target_include_directories(fuzz_request PRIVATE ${PROJECT_SOURCE_DIR}/server/include)
target_link_libraries(fuzz_request PRIVATE ballistic::logging nlohmann_json::nlohmann_json)
