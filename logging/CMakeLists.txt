find_package(ZLIB REQUIRED)
ballistic_add_module(logging
  SOURCES src/log.cpp
  PUBLIC ballistic::core
  PRIVATE nlohmann_json::nlohmann_json ZLIB::ZLIB)
