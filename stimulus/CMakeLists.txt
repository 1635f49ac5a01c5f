add_library(ballistic_stimulus
  src/skeleton.cpp
  src/bvh.cpp
  src/kinematics.cpp
  src/centre_of_mass.cpp
  src/flight.cpp
  src/source_jump.cpp
  src/appendix.cpp
  src/perturb.cpp
  src/resample.cpp
  src/align.cpp
  src/sphere.cpp
  src/synthetic.cpp
)
add_library(ballistic::stimulus ALIAS ballistic_stimulus)
target_include_directories(ballistic_stimulus PUBLIC include)
target_link_libraries(ballistic_stimulus PUBLIC glm::glm)
