// What an error is: its variety, one table saying what each variety is (error.cpp), and the
// spec the stimulus generator takes. Configs, the CLI, Python, sessions and reports ask the
// table for a variety's unit, direction words, paper condition and how a level becomes a spec;
// apply_error() reads from it which axes the error moves.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>

#include "ballistic/core/constants.h"
#include "ballistic/core/paper.h"

namespace ballistic::stimulus {

// Lateral: velocity added across the jump direction in the ground plane (positive to the
// jumper's left), ramped in and out as a horizontal error is; its spec's `horizontal` holds it.
enum class ErrorVariety { None, Horizontal, Vertical, Gravity, Composite, Lateral };

// The velocity an error adds to the root in the ground plane (the appendix's AddError, ramped in
// from 0.1 s to 0.2 s and out again by landing): none, along the jump direction, or across it
// (positive to the jumper's left, up x along).
enum class GroundAxis { None, Along, Across };

struct VarietyTraits {
  ErrorVariety variety;
  std::string_view name;                        // "horizontal", ...
  std::string_view unit;                        // of its levels and Table 2's values: "m/s" or "m/s^2"
  std::array<std::string_view, 2> directions;   // the words for sign +1 and -1 ("acceleration", "deceleration")
  GroundAxis ground;                            // its velocity in the ground plane (ErrorSpec::horizontal)
  bool vertical;                                // ... and upwards (ErrorSpec::vertical; Composite: its second part)
  bool gravity;                                 // it replaces the gravitational constant (ErrorSpec::gravity)
  std::array<std::optional<core::PaperCondition>, 2> paper;  // Table 1's condition for sign +1 and -1
  bool two_parts() const { return ground != GroundAxis::None && vertical; }
};
const VarietyTraits& traits(ErrorVariety v);
std::string_view variety_name(ErrorVariety v);   // traits(v).name
ErrorVariety parse_variety(std::string_view name);  // throws std::invalid_argument naming the varieties
std::string variety_names();                     // "horizontal, vertical, ... or composite" (not none)
// +1 or -1 for one of v's direction words; throws std::invalid_argument naming both.
int parse_direction(ErrorVariety v, std::string_view word);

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
// up; across it, to the left), negative for deceleration. A gravity error replaces the constant
// with `gravity` (m/s^2).
struct ErrorSpec {
  ErrorVariety variety = ErrorVariety::None;
  double horizontal = 0.0;  // m/s in the ground plane, along or across the jump as the variety says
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

// Table 2's terms: the value of no error of variety v (0 m/s, or core::kGravity m/s^2).
double zero_value(ErrorVariety v);
// The spec of a v error whose value in Table 2's terms is `value` (signed m/s; for gravity the
// constant, m/s^2) and, for a two-part variety, whose vertical part is `vertical` m/s.
ErrorSpec make_error(ErrorVariety v, double value, double vertical = 0.0);

}  // namespace ballistic::stimulus
