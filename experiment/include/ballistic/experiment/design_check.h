// check-design: a study design under test before anyone sits down. N whole studies of a config
// are simulated with its simulated observers and reported as `report` would; per condition, the
// group threshold's bias, spread between studies and interval coverage against the planted
// threshold, and the trials each participant needed, against the config's [check] tolerances.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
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
  // Of the studies, only those whose index is shard mod shards (a job array's task, say).
  int shard = 0, shards = 1;
  std::function<void(int done)> on_study;  // after each study, from any thread
};

// What one simulated study gave, all that the check's figures are made of (a shard's line).
struct StudyResult {
  int index = 0;  // 0-based; its seed is derive_seed(seed, {index})
  struct Condition {
    double group_threshold = NAN;           // Table 2's terms, as ConditionSummary's
    std::array<double, 2> group_ci{NAN, NAN};
    bool has_planted = false;
    double planted = 0, zero = 0;
    int n_trials = 0;
  };
  struct Comparison {
    std::string a, b;
    double ratio = NAN, p_threshold = NAN;
    std::array<double, 2> ratio_ci{NAN, NAN};
  };
  std::vector<Condition> conditions;
  std::vector<Comparison> comparisons;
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

// Simulates study `index` of the check (its seed derive_seed(options.seed, {index})) under a
// scratch folder, removed after it.
StudyResult simulate_study(const StudyConfig& config, const Sources& sources, const DesignCheckOptions& options, int index);

// Simulates the studies of options.shard (all of them by default) under scratch folders in the
// system's temporary directory (each removed after its study), in index order. Throws
// std::runtime_error for a study that cannot run.
std::vector<StudyResult> simulate_studies(const StudyConfig& config, const Sources& sources, const DesignCheckOptions& options);

// The check's figures from every study's result (in index order, as one run gives them, so that
// merged shards give the same figures to the last digit).
DesignCheck summarise_studies(const StudyConfig& config, const std::vector<StudyResult>& studies, int participants);

// simulate_studies then summarise_studies.
DesignCheck check_design(const StudyConfig& config, const Sources& sources, const DesignCheckOptions& options);

// One study's result as one line of JSON (a shard's line; Python's simulate_study gives it as a
// dict), and read back (throws std::invalid_argument saying what is malformed).
std::string study_result_json(const StudyResult& s);
StudyResult parse_study_result(const std::string& line);

// The check as check-design --json prints it (indented by 2).
std::string design_check_json(const DesignCheck& d);

// A shard as JSON lines: a header (the config's text and hash, seed, studies, participants,
// bootstrap, shard and shards), then one line per study.
std::string shard_lines(const StudyConfig& config, const DesignCheckOptions& options, const std::vector<StudyResult>& studies);

// Shards read back and put together: their config, options and every study in index order.
// Throws std::runtime_error naming the file for a malformed shard, shards of different
// configs, seeds, counts or bootstraps, a shard given twice or one missing.
struct MergedShards {
  StudyConfig config;
  DesignCheckOptions options;
  std::vector<StudyResult> studies;
};
MergedShards merge_shards(const std::vector<std::filesystem::path>& files);

}  // namespace ballistic::experiment
