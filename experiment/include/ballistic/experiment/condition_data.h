// Which logged trials count for a condition, and the data its fits are made of: one rule for
// the running fit that retires staircases, the report and check-design.
#pragma once

#include <vector>

#include "ballistic/analysis/fit.h"
#include "ballistic/experiment/config.h"
#include "ballistic/logging/log.h"

namespace ballistic::experiment {

using TrialRefs = std::vector<const logging::TrialRecord*>;

// A test trial of condition k that counts: shown at one of k's levels and not put back.
bool counts_for(const logging::TrialRecord& r, const Condition& k);

// A catch trial that counts as one of k's noise trials: not put back and drawn in k's render
// mode (logs written before the render mode was recorded drew every catch trial as the character).
bool is_noise_for(const logging::TrialRecord& r, const Condition& k);

// k's fit data, in log order: its counted test trials at their levels (magnitudes, k's unit)
// and, in yes/no, its noise trials at level 0 (empty data when there are none).
analysis::Data fit_data(const TrialRefs& trials, const Condition& k, core::Task task);

// The study's threshold target as the fits take it.
inline analysis::Target analysis_target(const ThresholdTarget& t) {
  return t.probability ? analysis::Target::probability(t.value) : analysis::Target::dprime(t.value);
}

}  // namespace ballistic::experiment
