# ballistic_add_module(NAME SOURCES src... [PUBLIC deps...] [PRIVATE deps...])
#   One module folder, one static library: target ballistic_NAME, alias ballistic::NAME, public
#   headers in NAME/include (ballistic/NAME/*.h and the umbrella ballistic/NAME.h), C++20 for
#   its users too. PUBLIC lists what its public headers need, PRIVATE what only its sources do.
function(ballistic_add_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  add_library(ballistic_${name} ${ARG_SOURCES})
  add_library(ballistic::${name} ALIAS ballistic_${name})
  target_include_directories(ballistic_${name} PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
  target_compile_features(ballistic_${name} PUBLIC cxx_std_20)
  target_link_libraries(ballistic_${name} PUBLIC ${ARG_PUBLIC} PRIVATE ${ARG_PRIVATE})
endfunction()
