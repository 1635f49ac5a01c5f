// Physical constants and the paper's defaults, in SI units, each defined here once.
#pragma once

namespace ballistic::core {

// m/s^2, y up: the nominal gravitational constant of the paper (and of unperturbed motion).
inline constexpr double kGravity = -9.8;

// The sensitivity at which Reitsma & Pollard (2003) read their thresholds (Table 2): d' = 0.25.
inline constexpr double kPaperTargetDprime = 0.25;

}  // namespace ballistic::core
