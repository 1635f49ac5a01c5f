// check-design: a study design under test before anyone sits down. N whole studies of a config
// are simulated with its simulated observers and reported as `report` would; per condition, the
// group threshold's bias, spread between studies and interval coverage against the planted
// threshold, and the trials each participant needed, against the config's [check] tolerances.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "ballistic/experiment/config.h"
#include "ballistic/experiment/session.h"

namespace ballistic::experiment {

struct DesignCheckOptions {
  int studies = 20;
  int participants = 12;      // per study
  std::uint64_t seed = 1;     // study s is simulated with seed derive_seed(seed, {s})
  int threads = 2;            // studies run side by side
  int bootstrap = 200;        // samples per group interval
  std::function<void(int done)> on_study;  // after each study, from any thread
};

struct ConditionCheck {
  std::string id, unit;
  bool has_truth = false;  // the paper observer's planted threshold (other observers: none)
  double truth = 0;        // Table 2's terms
  double mean = 0, bias = 0, sd = 0;  // of the group thresholds (ConditionSummary::group_threshold) over the studies that fitted
  double coverage = 0;     // share of their 95 % intervals holding the truth
  double mean_trials = 0;  // test trials per participant
  int fitted = 0;          // studies whose group fit gave a threshold
  std::vector<std::string> failures;  // "bias 0.031 exceeds max_bias 0.02", ...
};

// One comparison of the report (ComparisonSummary) over every study.
struct ComparisonCheck {
  std::string a, b;
  bool has_truth = false;   // both conditions plant a threshold
  double truth = NAN;       // the planted ratio b / a (magnitudes)
  double mean_ratio = NAN;  // over the studies that gave one
  double power = NAN;       // share of the studies with p (thresholds) < 0.05
  double ratio_coverage = NAN;  // share whose 95 % ratio interval holds the planted ratio
  int tested = 0;           // studies that gave a ratio
};

struct DesignCheck {
  int studies = 0, participants = 0;
  bool tolerances_set = false;  // the config has a [check] tolerance: without one, nothing can fail
  std::vector<ConditionCheck> conditions;
  std::vector<ComparisonCheck> comparisons;
  bool ok() const;  // no failures
};

// Simulates the studies under a scratch folder in the system's temporary directory (removed
// after each study). Throws std::runtime_error for a study that cannot run.
DesignCheck check_design(const StudyConfig& config, const Sources& sources, const DesignCheckOptions& options);

}  // namespace ballistic::experiment
