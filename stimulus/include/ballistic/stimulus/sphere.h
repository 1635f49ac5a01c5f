// The sphere stimulus: a ball on the centre-of-mass path of a motion, for human-vs-sphere studies.
#pragma once

#include "ballistic/stimulus/centre_of_mass.h"
#include "ballistic/stimulus/motion.h"

namespace ballistic::stimulus {

// A one-joint motion ("Sphere", channels Xposition Yposition Zposition) whose root follows the
// centre of mass of `motion`, frame for frame, at the same rate. It is valid BVH.
Motion sphere_motion(const Motion& motion, ComModel model = ComModel::DeLeva1996);

}  // namespace ballistic::stimulus
