add_library(ballistic_logging src/log.cpp)
add_library(ballistic::logging ALIAS ballistic_logging)
target_include_directories(ballistic_logging PUBLIC include)
target_link_libraries(ballistic_logging PRIVATE nlohmann_json::nlohmann_json)
