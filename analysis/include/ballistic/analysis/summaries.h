// A study's statistics as a report gives them, each with a status and a message when there is
// no answer (Ceres' Solver::Summary style), never an exception for "these data say nothing":
// a condition's threshold with its bootstrap interval, a group's threshold, the mean of the
// participants' thresholds, Table 1's sensitivity line, rating ROCs by level, and the tests of
// two conditions against each other.
//
//   ThresholdSummary s = pooled_threshold(data, fit_options, {Family::SignalDetection}, bootstrap_options);
//   if (!s.ok) std::puts(s.message.c_str());   // e.g. "fit_best: no family fits (...)"
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "ballistic/analysis/bootstrap.h"
#include "ballistic/analysis/detection.h"
#include "ballistic/analysis/fit.h"
#include "ballistic/analysis/group.h"

namespace ballistic::analysis {

// A threshold (a level: a magnitude in the data's unit) with its 95 % bootstrap interval.
struct ThresholdSummary {
  bool ok = false;                          // a model fits and reaches the target
  std::string message;                      // why not, or why the interval is missing
  FitResult fit;                            // the model chosen (valid when ok)
  double threshold = NAN;
  std::array<double, 2> ci{NAN, NAN};       // NaN when too few refits reach the target (message says)
  std::vector<double> samples;              // the bootstrap's refitted thresholds, NaN where one failed
};
// The family of `families` of highest likelihood that reaches the bootstrap's target, its
// threshold there and the interval of a bootstrap under it (`options.family` is ignored).
ThresholdSummary pooled_threshold(const Data& data, FitOptions options, const std::vector<core::Family>& families,
                                  const BootstrapOptions& bootstrap);

// The fit of `options.family` (not refused when the solver did not converge: the message says
// so), its threshold at the bootstrap's target and the bootstrap's interval.
ThresholdSummary fitted_threshold(const Data& data, const FitOptions& options, const BootstrapOptions& bootstrap);

// The group threshold (group_threshold) or why there is none.
struct GroupSummary {
  bool ok = false;
  std::string message;
  GroupThreshold group;
};
GroupSummary group_summary(const std::vector<Data>& participants, const FitOptions& options, const std::vector<core::Family>& families,
                           const Target& target);

// The mean of the finite values with its standard error and 95 % t interval (NaN for fewer
// than two), and how many values were left out as not finite.
struct MeanSummary {
  int n = 0, left_out = 0;
  double mean = NAN, sem = NAN;
  std::array<double, 2> ci{NAN, NAN};
};
MeanSummary mean_with_t_interval(const std::vector<double>& values);

// Table 1's form: d' in three bins of level (terciles of the tested levels, at least 9 trials),
// regressed through the origin. Yes/no takes the false-alarm rate of `false_alarms` of
// `noise_trials` catch trials; 2AFC the proportion correct. A line of 0, 0 with fewer trials.
struct LevelResponse {
  double level;
  bool positive;
};
Line sensitivity_line(std::vector<LevelResponse> tests, core::Task task, int false_alarms, int noise_trials);

// A test trial's 0-9 rating (the paper's scale), with its level and answer.
struct RatedTrial {
  double level;
  int rating;
  bool positive;
};
// The binormal rating ROC of one band of test trials by level against the noise trials.
struct RocBand {
  double level = 0;            // the band's mean |E|
  int trials = 0;              // its test trials
  double dprime = NAN, dprime_se = NAN;  // d_a and its standard error
  double yes_no_dprime = NAN;  // from the "error" answers alone
  bool from_ratings = false;   // false: the ratings were degenerate, dprime is the yes/no one
  double mu = 0, sigma = 1;    // the fitted signal distribution (for a plot)
  std::array<double, 10> hit{}, false_alarm{};  // the empirical ROC: P(rating <= r) on signal, on noise
};
// Three bands (terciles by level) of at least 30 test trials against at least 10 noise trials;
// none with fewer.
std::vector<RocBand> rating_roc_bands(std::vector<RatedTrial> tests, const RatingData& noise);

// What makes a threshold estimate untrustworthy, in words for a report's flags: "no estimate"
// (NaN), "outside its interval", "slope at its bound", "outside the levels tested (LO-HI)". Each
// argument that does not apply may be NaN (an interval, the tested range) or false.
std::vector<std::string> estimate_flags(double threshold, std::array<double, 2> ci, bool slope_at_bound,
                                        std::array<double, 2> tested = {NAN, NAN});

// Two conditions' thresholds compared, b over a (as magnitudes).
struct ThresholdComparison {
  double ratio = NAN;
  std::array<double, 2> ratio_ci{NAN, NAN};   // from the two bootstraps, sample by sample
  // The likelihood-ratio test of one function for both against one each (compare_conditions).
  bool tested = false;
  std::string message;                        // why there is no test, when there is none
  ComparisonResult lr;
  // The sign-flip test of the participants' log threshold ratios, over those with a finite,
  // positive threshold in both; the rest are counted, not used.
  double p_paired = NAN;
  int participants = 0, left_out = 0;
};
// a and b: each condition's data, pooled threshold summary and participants' thresholds (by id).
ThresholdComparison compare_thresholds(const Data& a, const Data& b, const ThresholdSummary& ta, const ThresholdSummary& tb,
                                       const std::map<std::string, double>& people_a, const std::map<std::string, double>& people_b,
                                       const FitOptions& options, const ComparisonOptions& lr, std::uint64_t seed);

}  // namespace ballistic::analysis
