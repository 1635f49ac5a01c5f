find_package(glfw3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET GLOBAL epoxy)  # GLOBAL: the display tests use it too
# Debian's OpenImageIO CMake config names a missing opencv4 folder; its pkg-config module works.
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
pkg_check_modules(X11 REQUIRED IMPORTED_TARGET x11)  # the window's X error handler

ballistic_add_module(display
  SOURCES
    src/scene.cpp
    src/window.cpp
    src/gl_objects.cpp
    src/renderer.cpp
    src/presenter.cpp
    src/offscreen.cpp
    src/screens.cpp
  PUBLIC ballistic::core ballistic::stimulus glm::glm
  PRIVATE glfw PkgConfig::EPOXY PkgConfig::OIIO PkgConfig::X11)
