# `cmake --install BUILD --prefix P`: the modules' libraries and headers (ballistic_add_module),
# the program in bin/, its drawing and server libraries in lib/ballistic/ (where the program looks), and a
# CMake package (lib/cmake/ballistic) and a pkg-config file (lib/pkgconfig/ballistic.pc).
include(CMakePackageConfigHelpers)
set(BALLISTIC_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/ballistic)
install(TARGETS ballistic RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS ballistic_drawing ballistic_server_module LIBRARY DESTINATION lib/ballistic)
install(EXPORT ballisticTargets NAMESPACE ballistic:: DESTINATION ${BALLISTIC_CMAKE_DIR})
configure_package_config_file(cmake/ballisticConfig.cmake.in ${PROJECT_BINARY_DIR}/ballisticConfig.cmake
                              INSTALL_DESTINATION ${BALLISTIC_CMAKE_DIR} PATH_VARS CMAKE_INSTALL_BINDIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/ballisticConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/ballisticConfig.cmake ${PROJECT_BINARY_DIR}/ballisticConfigVersion.cmake
        DESTINATION ${BALLISTIC_CMAKE_DIR})
file(RELATIVE_PATH BALLISTIC_PC_UP "/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/")  # the .pc finds its prefix from where it lies
string(REGEX REPLACE "/$" "" BALLISTIC_PC_UP "${BALLISTIC_PC_UP}")
configure_file(cmake/ballistic.pc.in ${PROJECT_BINARY_DIR}/ballistic.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/ballistic.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
