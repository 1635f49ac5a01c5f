# ballistic_add_module(NAME SOURCES src... [PUBLIC deps...] [PRIVATE deps...])
#   One module folder, one static library: target ballistic_NAME, alias ballistic::NAME (also its
#   exported name), public headers in NAME/include (ballistic/NAME/*.h and the umbrella
#   ballistic/NAME.h), C++20 for its users too. PUBLIC lists what its public headers need,
#   PRIVATE what only its sources do. `cmake --install` puts the library in lib/ and the
#   headers in include/, in the export set ballisticTargets.
include(GNUInstallDirs)

function(ballistic_add_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  add_library(ballistic_${name} ${ARG_SOURCES})
  add_library(ballistic::${name} ALIAS ballistic_${name})
  set_target_properties(ballistic_${name} PROPERTIES EXPORT_NAME ${name})
  target_include_directories(ballistic_${name} PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                      $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_features(ballistic_${name} PUBLIC cxx_std_20)
  target_link_libraries(ballistic_${name} PUBLIC ${ARG_PUBLIC} PRIVATE ${ARG_PRIVATE})
  install(TARGETS ballistic_${name} EXPORT ballisticTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()
