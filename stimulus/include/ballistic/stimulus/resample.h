// Resampling a motion to another frame rate (paper: 120 Hz capture, 30 Hz display).
#pragma once

#include "ballistic/stimulus/motion.h"

namespace ballistic::stimulus {

// Samples the motion every 1/fps seconds from its first frame to no later than its last,
// interpolating channels linearly (rotations along the shorter way round). An integer ratio
// such as 120 -> 30 Hz picks every 4th frame exactly. Throws std::invalid_argument for fps <= 0.
void resample(const Motion& motion, double fps, Motion& out);
Motion resample(const Motion& motion, double fps);

}  // namespace ballistic::stimulus
