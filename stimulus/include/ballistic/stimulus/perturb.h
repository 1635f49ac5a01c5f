// Stimulus generation: one call turns a prepared source jump and an error spec into the motion
// with that error, following the paper's appendix.
#pragma once

#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "ballistic/core/constants.h"
#include "ballistic/stimulus/motion.h"
#include "ballistic/stimulus/source_jump.h"

namespace ballistic::stimulus {

enum class ErrorVariety { None, Horizontal, Vertical, Gravity, Composite };

std::string_view variety_name(ErrorVariety v);  // "none", "horizontal", ...
// Parses "none", "horizontal", "vertical", "gravity", "composite"; throws std::invalid_argument.
ErrorVariety parse_variety(std::string_view name);

// Where a warped flight's (vertical or gravity error's) landing seam is closed.
//  Paper: the appendix's Deseam, a cubic added to the root height from 0.2 s after takeoff to
//    the landing frame, so the flight meets the source's landing position and velocity there;
//    the frames after it are the source's unchanged. The flight's second half then carries the
//    velocity correction, as the paper's stimuli did. The default, for replication.
//  AfterLanding: the flight stays exactly ballistic (eq. 2's effective gravity is the one asked
//    for, and the metric sees a pure error); the first 0.1 s after landing rejoin the source's
//    path instead, where the landing crouch hides it. For studies of the metric itself.
enum class Deseam { Paper, AfterLanding };
std::string_view deseam_name(Deseam d);  // "paper", "after-landing"
// Parses "paper" or "after-landing"; throws std::invalid_argument.
Deseam parse_deseam(std::string_view name);

// The error to add. Velocity errors are in m/s, positive for acceleration (along the jump, or
// up), negative for deceleration. A gravity error replaces the constant with `gravity` (m/s^2).
struct ErrorSpec {
  ErrorVariety variety = ErrorVariety::None;
  double horizontal = 0.0;  // m/s, Horizontal and Composite
  double vertical = 0.0;    // m/s, Vertical and Composite
  double gravity = core::kGravity;    // m/s^2, Gravity only
  Deseam deseam = Deseam::Paper;      // Vertical, Gravity and Composite: where the seam is closed

  static ErrorSpec none() { return {}; }
  static ErrorSpec horizontal_error(double e) { return {ErrorVariety::Horizontal, e, 0.0, core::kGravity}; }
  static ErrorSpec vertical_error(double e) { return {ErrorVariety::Vertical, 0.0, e, core::kGravity}; }
  static ErrorSpec gravity_error(double g) { return {ErrorVariety::Gravity, 0.0, 0.0, g}; }
  static ErrorSpec composite_error(double h, double v) { return {ErrorVariety::Composite, h, v, core::kGravity}; }
};

// Sane ranges: |velocity error| <= 5 m/s, gravity in [-50, -1] m/s^2, all finite.
// Throws std::invalid_argument naming the field and the range.
void validate(const ErrorSpec& spec);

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
