// The vocabulary of a trial that the session, the log, the report and the display share: what
// kind of trial it is and how its motion is drawn. Each name is written once, in trial.cpp.
#pragma once

#include <string_view>

namespace ballistic::core {

// Test: a condition's error at a level its staircase, QUEST+ or fixed levels chose. Catch: an
// unchanged motion (yes/no), a noise trial. Training: practice before the test, never fitted.
enum class TrialKind { Test, Catch, Training };
std::string_view trial_kind_name(TrialKind k);   // "test", "catch", "training"
TrialKind parse_trial_kind(std::string_view s);  // throws std::invalid_argument

// How a trial's motion is drawn: the character, or a sphere on its centre-of-mass path.
enum class Render { Human, Sphere };
std::string_view render_name(Render r);          // "human", "sphere"
Render parse_render(std::string_view s);         // throws std::invalid_argument

}  // namespace ballistic::core
