// ballistic::stimulus: the motions a participant sees. Skeletons and motions, BVH read and write,
// forward kinematics, the centre of mass, flight-phase detection, the paper's appendix routines
// (AddError, Rampin, GetPosition, Duration, Timewarp, Deseam) behind apply_error(), the table of
// error varieties, alignment, 120 -> 30 Hz resampling, the built-in synthetic jumps and the
// sphere on the centre-of-mass path.
// A pure library: no global state, no I/O but the explicit BVH functions. Depends on core and GLM.
//
// The namespace scheme, the same in every module, is written once in ballistic/core.h.
#pragma once

#include "ballistic/stimulus/align.h"
#include "ballistic/stimulus/appendix.h"
#include "ballistic/stimulus/bvh.h"
#include "ballistic/stimulus/centre_of_mass.h"
#include "ballistic/stimulus/error.h"
#include "ballistic/stimulus/flight.h"
#include "ballistic/stimulus/kinematics.h"
#include "ballistic/stimulus/motion.h"
#include "ballistic/stimulus/perturb.h"
#include "ballistic/stimulus/resample.h"
#include "ballistic/stimulus/source_jump.h"
#include "ballistic/stimulus/sphere.h"
#include "ballistic/stimulus/synthetic.h"
