find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
pkg_check_modules(SQLITE REQUIRED IMPORTED_TARGET sqlite3)
pkg_check_modules(LIBPQ REQUIRED IMPORTED_TARGET libpq)
find_package(ZLIB REQUIRED)

ballistic_add_module(server
  SOURCES
    src/database.cpp
    src/database_sqlite.cpp
    src/database_postgres.cpp
    src/store.cpp
    src/wire.cpp
    src/service.cpp
    src/client_files.cpp
    src/http.cpp
    src/participate.cpp
    src/export.cpp
  PUBLIC ballistic::experiment ballistic::logging
  PRIVATE PkgConfig::HTTPLIB PkgConfig::SQLITE PkgConfig::LIBPQ nlohmann_json::nlohmann_json ZLIB::ZLIB Threads::Threads)

# serve, participate and export as a library the program loads when one of them runs: cpp-httplib
# (with OpenSSL), SQLite and libpq add about 12 ms to a process's start, which no other command
# should pay. It lands beside the program, where the program looks first.
add_library(ballistic_server_module MODULE src/commands.cpp)
set_target_properties(ballistic_server_module PROPERTIES OUTPUT_NAME ballistic_server LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}
                      CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_link_libraries(ballistic_server_module PRIVATE ballistic::server CLI11::CLI11)
target_link_options(ballistic_server_module PRIVATE -Wl,--no-undefined -Wl,--exclude-libs,ALL)
add_dependencies(ballistic ballistic_server_module)
