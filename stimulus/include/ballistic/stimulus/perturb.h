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

// The error to add. Velocity errors are in m/s, positive for acceleration (along the jump, or
// up), negative for deceleration. A gravity error replaces the constant with `gravity` (m/s^2).
struct ErrorSpec {
  ErrorVariety variety = ErrorVariety::None;
  double horizontal = 0.0;  // m/s, Horizontal and Composite
  double vertical = 0.0;    // m/s, Vertical and Composite
  double gravity = core::kGravity;    // m/s^2, Gravity only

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
// How long after landing a warped flight's velocity seam is closed (the paper's 0.1 s factor).
inline constexpr double kLandingSeam = 0.1;  // s

// Reusable scratch memory: after the first few calls apply_error allocates nothing.
struct StimulusWorkspace {
  std::vector<double> u, v;
  std::vector<glm::dvec3> root, base;
};

struct StimulusSummary {
  FlightPhase flight;                // the output's flight, frames of the output (end: first frame at or after landing)
  double predicted_duration = 0.0;   // Duration()'s flight time t_n, s (the source's for h errors)
};

// Writes into `out` (its buffers are reused) the source motion with the error added at the
// source's capture rate: frames before the flight are identical, the flight carries the error,
// and the frames after it are the source's, moved by the landing offset (appendix: "the position
// change of the last frame of the flight phase was added to all subsequent frames"); a warped
// flight's velocity seam is closed in the first 0.1 s after landing (deseam_after_landing).
// Throws std::invalid_argument for a bad spec, std::domain_error for a jump that cannot land.
StimulusSummary apply_error(const SourceJump& source, const ErrorSpec& spec, Motion& out,
                            StimulusWorkspace& workspace);

// Convenience form that allocates its own output.
Motion apply_error(const SourceJump& source, const ErrorSpec& spec);

}  // namespace ballistic::stimulus
