ballistic_add_module(stimulus
  SOURCES
    src/skeleton.cpp
    src/bvh.cpp
    src/kinematics.cpp
    src/centre_of_mass.cpp
    src/flight.cpp
    src/source_jump.cpp
    src/appendix.cpp
    src/error.cpp
    src/perturb.cpp
    src/resample.cpp
    src/align.cpp
    src/sphere.cpp
    src/synthetic.cpp
  PUBLIC ballistic::core glm::glm)
