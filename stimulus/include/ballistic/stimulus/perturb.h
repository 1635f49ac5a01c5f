// Stimulus generation: one call turns a prepared source jump and an error spec into the motion
// with that error, following the paper's appendix.
#pragma once

#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "ballistic/core/constants.h"
#include "ballistic/stimulus/error.h"
#include "ballistic/stimulus/motion.h"
#include "ballistic/stimulus/source_jump.h"

namespace ballistic::stimulus {

// Where the error sits, from the paper: ramped in from 0.1 s to 0.2 s after the flight starts.
inline constexpr double kRampStart = 0.1;  // s
inline constexpr double kRampEnd = 0.2;    // s
// Deseam::AfterLanding: how long after landing the seam is closed (the paper's 0.1 s factor).
inline constexpr double kLandingSeam = 0.1;  // s
// Deseam::Paper: where the seam's window starts, seconds after takeoff: 0.2 s, after the
// vertical error's ramp. A gravity error has no ramp, and a flight under high gravity can be
// shorter than 0.4 s (0.15 s at -19 m/s^2 on the built-in jumps): its window starts no later
// than half-way through the flight.
constexpr double paper_seam_start(bool vertical_error, double flight_time) {
  return vertical_error || flight_time >= 2 * kRampEnd ? kRampEnd : 0.5 * flight_time;
}

// Reusable scratch memory: after the first few calls apply_error allocates nothing.
struct StimulusWorkspace {
  std::vector<double> u, v;
  std::vector<glm::dvec3> root, base;
};

struct StimulusSummary {
  FlightPhase flight;                // the output's flight, frames of the output (end: its landing frame)
  double predicted_duration = 0.0;   // Duration()'s flight time t_n, s (the source's for h errors)
};

// Writes into `out` (its buffers are reused) the source motion with the error added at the
// source's capture rate: frames up to takeoff are identical, the flight carries the error, and
// the frames after it are the source's, moved horizontally by the landing offset (appendix: "the
// position change of the last frame of the flight phase was added to all subsequent frames").
// A warped flight lasts Duration's t_n rounded to whole frames (the appendix rounds too), so the
// source's frames after landing follow unresampled, a whole number of frames later; the seam
// where they meet the flight (the rounding's few millimetres, the new landing velocity) is closed
// where spec.deseam says.
// Throws std::invalid_argument for a bad spec, std::domain_error for a jump that cannot land.
StimulusSummary apply_error(const SourceJump& source, const ErrorSpec& spec, Motion& out,
                            StimulusWorkspace& workspace);

// Convenience form that allocates its own output.
Motion apply_error(const SourceJump& source, const ErrorSpec& spec);

}  // namespace ballistic::stimulus
