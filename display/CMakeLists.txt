find_package(glfw3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)
# Debian's OpenImageIO CMake config names a missing opencv4 folder; its pkg-config module works.
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)

add_library(ballistic_display
  src/scene.cpp
  src/window.cpp
  src/gl_program.cpp
  src/renderer.cpp
  src/presenter.cpp
  src/offscreen.cpp
  src/screens.cpp
)
add_library(ballistic::display ALIAS ballistic_display)
target_include_directories(ballistic_display PUBLIC include)
target_link_libraries(ballistic_display PUBLIC ballistic::stimulus glm::glm PRIVATE glfw PkgConfig::EPOXY PkgConfig::OIIO)
