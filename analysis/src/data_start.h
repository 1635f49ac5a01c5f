// A cold fit's start read off its data, in place of a search of a grid of starts. Internal to the
// analysis library.
#pragma once

#include "likelihood_model.h"

namespace ballistic::analysis::detail {

// The threshold and slope (u[0], u[1], in the model's box) of the straight line, weighted by
// trials, through the data's response rates made monotone (pool-adjacent-violators) and put on
// the family's standard scale at the lapse and guess rate or criterion that u[2] and u[3] hold
// (the sigmoid's quantile, or d', or log d'). Levels whose rate lies within 2 % of the
// function's floor or ceiling, or whose d' is at most 0.05, say little and are left out. False, with u unchanged, when fewer
// than two levels are left or the line does not rise.
bool data_start(const Model& m, double u[4]);

}  // namespace ballistic::analysis::detail
