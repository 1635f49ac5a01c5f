find_package(Ceres REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
# Debian's OpenImageIO CMake config names a missing opencv4 folder; its pkg-config module works.
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)

add_library(ballistic_analysis
  src/fit.cpp
  src/bootstrap.cpp
  src/detection.cpp
  src/metric.cpp
  src/plot.cpp
)
add_library(ballistic::analysis ALIAS ballistic_analysis)
target_include_directories(ballistic_analysis PUBLIC include)
# staircase supplies the normal distribution functions (std only).
target_link_libraries(ballistic_analysis PUBLIC ballistic::stimulus ballistic::staircase
                      PRIVATE Ceres::ceres Eigen3::Eigen PkgConfig::OIIO Threads::Threads)
