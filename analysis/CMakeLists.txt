find_package(Ceres REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
# Debian's OpenImageIO CMake config names a missing opencv4 folder; its pkg-config module works.
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)

ballistic_add_module(analysis
  SOURCES
    src/fit.cpp
    src/cold_fit.cpp
    src/data_start.cpp
    src/start_grid.cpp
    src/newton.cpp
    src/refitter.cpp
    src/group.cpp
    src/data_tsv.cpp
    src/bootstrap.cpp
    src/detection.cpp
    src/metric.cpp
    src/plot.cpp
    src/summaries.cpp
  PUBLIC ballistic::core ballistic::stimulus
  PRIVATE Ceres::ceres Eigen3::Eigen Threads::Threads)

# The PNG writer of plots, a library of its own: only what draws links OpenImageIO.
add_library(ballistic_analysis_png src/plot_png.cpp)
add_library(ballistic::analysis_png ALIAS ballistic_analysis_png)
target_link_libraries(ballistic_analysis_png PUBLIC ballistic::analysis PRIVATE PkgConfig::OIIO)
set_target_properties(ballistic_analysis_png PROPERTIES EXPORT_NAME analysis_png)
install(TARGETS ballistic_analysis_png EXPORT ballisticTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
