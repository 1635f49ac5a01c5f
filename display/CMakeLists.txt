if(EMSCRIPTEN)
  # In the browser (web/): the window on the page's canvas, and the renderer on WebGL 2, from the
  # same sources. Presenting, screens and offscreen capture block or need OpenImageIO, so the
  # page's client has its own loop on the browser's animation frames.
  ballistic_add_module(display
    SOURCES
      src/scene.cpp
      src/window_web.cpp
      src/gl_objects.cpp
      src/renderer.cpp
      src/pacing.cpp
    PUBLIC ballistic::core ballistic::stimulus glm::glm)
  target_link_options(ballistic_display INTERFACE -sUSE_GLFW=3 -sMIN_WEBGL_VERSION=2 -sMAX_WEBGL_VERSION=2)
  return()
endif()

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
    src/pacing.cpp
    src/presenter.cpp
    src/offscreen.cpp
    src/screens.cpp
  PUBLIC ballistic::core ballistic::stimulus glm::glm
  PRIVATE glfw PkgConfig::EPOXY PkgConfig::OIIO PkgConfig::X11)
