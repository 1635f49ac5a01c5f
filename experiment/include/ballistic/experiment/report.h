// The report of a study folder: per-condition thresholds (pooled and per participant) with
// bootstrap intervals, a sensitivity table like the paper's Table 1, a threshold table like its
// Table 2 beside the paper's values, plots, and the trials as CSV.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "ballistic/core/constants.h"
#include "ballistic/analysis/summaries.h"
#include "ballistic/core/psychometric.h"
#include "ballistic/experiment/session.h"
#include "ballistic/logging/log.h"

namespace ballistic::experiment {

struct ReportOptions {
  // Where every threshold is read, a d' or (2AFC) a probability of a correct answer, at most one
  // set; neither (the default): the study config's target (StudyConfig::target).
  std::optional<double> target_dprime, target_probability;
  int bootstrap = 500;
  std::uint64_t seed = 1;
  int threads = 2;  // of the bootstrap
  // A session that does not verify (logging::check_session) stops the report, unless forced:
  // then its records that verify are used and the report lists what it left out.
  bool force = false;
  // Only complete sessions are used, unless this is set: running (crashed) and aborted (quit)
  // ones are left out and listed.
  bool include_incomplete = false;
  // A report is of one study: sessions of several under the folder are refused, naming them,
  // unless this names the one to report.
  std::string study;
  // An existing report in the output folder (report.md or report.json) is refused unless this is set.
  bool overwrite = false;
};

// A session the report did not use whole (unfinished, or damaged and forced), and why.
struct LeftOut {
  std::string session;  // its folder
  std::string problem;  // "FILE:LINE: what is wrong"
  int used = 0, dropped = 0;  // records used, and log lines or manifest-counted trials left out
};

struct ConditionSummary {
  std::string id, error, direction, render, unit;
  double zero = 0;                      // the value of no error: 0 m/s, or the constant gravity -9.8 m/s^2
  double threshold = 0;                 // Table 2's terms: signed m/s, or the gravitational constant
  std::array<double, 2> threshold_ci{};
  int n_trials = 0;
  double paper = 0;                     // Table 2's value, when the condition has one
  bool has_paper = false;
  double planted = 0;                   // the paper observer's d' = target point (simulations)
  bool has_planted = false;
  double line_intercept = 0, line_slope = 0;  // Table 1-like: d' on |E| through the origin
  // Yes/no: the catch trials of the condition's render mode (its noise trials, shared by every
  // condition drawn the same way) and the share answered "error"; NaN without any.
  int catch_trials = 0;
  double false_alarm_rate = NAN;
  // The model: the family of highest likelihood on the pooled data among the power-law SDT
  // ("sdt"), the SDT line with an intercept ("sdt-linear", Table 1's form) and Weibull, of those
  // that reach the target; the per-participant fits use it too.
  std::optional<core::Family> family;  // none: no model fits and reaches the target
  // The paper's way: each participant's threshold with its bootstrap interval, then the group
  // mean of the finite ones with its standard error and 95 % t interval (NaN for fewer than 2).
  struct Participant {
    std::string id;
    double threshold = NAN;
    std::array<double, 2> threshold_ci{NAN, NAN};
    int n_trials = 0;
    std::string note;  // why the threshold or its interval is missing, or the fit did not converge
    // What makes the estimate untrustworthy (analysis::estimate_flags); a flagged participant is
    // left out of the group mean and the paired test.
    std::vector<std::string> flags;
  };
  std::vector<Participant> participants;
  double group_mean = NAN, group_sem = NAN;
  std::array<double, 2> group_ci{NAN, NAN};
  int group_n = 0;
  // The group threshold to report (analysis::group_threshold): one fit of every participant's
  // trials with a shared sensitivity function and, in yes/no, each participant's own criterion;
  // its jackknife standard error and 95 % interval across participants, and the standard error
  // the design promised (the expected information of the trials as placed). Yes/no fits the
  // paper's line without lapses; 2AFC chooses among the pooled fit's families.
  double group_threshold = NAN, group_se = NAN, group_design_se = NAN;
  std::array<double, 2> group_threshold_ci{NAN, NAN};
  std::optional<core::Family> group_family;
  // Composite conditions: the threshold's horizontal and vertical parts (m/s) and the metric's
  // eq. 8 for them (1 would put the threshold on the metric's boundary).
  struct Composite { double horizontal = 0, vertical = 0, eq8 = 0; };
  std::optional<Composite> composite;
  std::vector<double> threshold_samples;  // the bootstrap's refitted levels (magnitudes), NaN where one failed; not written
  // With ratings: the binormal rating ROC (analysis::rating_roc_bands) of each third of the test
  // trials by level against the mode's catch trials, beside the band's yes/no d'.
  std::vector<analysis::RocBand> roc;
  // The pooled and group thresholds' flags (analysis::estimate_flags), as "pooled: ..." and "group: ...".
  std::vector<std::string> flags;
  // Why an estimate above is missing or incomplete ("pooled fit: ...", "group fit: ..."), in the
  // words of the analysis that gave no answer.
  std::vector<std::string> notes;
};

// Two conditions compared: every pair that differs only in render mode (human vs sphere), and
// the config's `compare` pairs.
struct ComparisonSummary {
  std::string a, b;                          // condition ids
  double threshold_a = NAN, threshold_b = NAN;  // Table 2's terms, as their ConditionSummary
  // The primary answer: b's group threshold over a's (as magnitudes, levels) with its 95 %
  // jackknife interval over participants, which holds it, and its natural log with that s.e.
  double ratio = NAN;
  std::array<double, 2> ratio_ci{NAN, NAN};
  double log_ratio = NAN, log_ratio_se = NAN;
  // ... and its test: the likelihood-ratio test of equal group thresholds, each condition's
  // slope, lapse and criteria free (analysis::equal_threshold_test, chi-squared(1)).
  double p_threshold = NAN;
  // Likelihood-ratio test of one whole psychometric function for both against one each, on
  // every trial pooled: Monte Carlo p (ReportOptions::bootstrap samples under the shared fit)
  // and the chi-squared approximation. It can find functions different whose thresholds are not.
  double p_lr = NAN, p_lr_asymptotic = NAN;
  double p_paired = NAN;                     // sign-flip test of the participants' log threshold ratios
  int participants = 0;                      // ... those with both thresholds
  int participants_left_out = 0;             // ... and those without (b's participants lacking either)
  std::vector<std::string> left_out_why;     // "ID: why", for each participant left out of the paired test
  std::string note;                          // why there is no likelihood-ratio test, when there is none
};

// Every session under `dir`, verified (in folder order). Throws std::runtime_error when there
// are none.
std::vector<logging::SessionCheck> check_sessions(const std::filesystem::path& dir);

// How one session used went: its trials, put-backs, late, fast and anticipated answers, and
// stimuli shown again after a pause (the last three for people's sessions).
struct SessionSummary {
  std::string participant, session;
  logging::SessionState state = logging::SessionState::Running;
  std::string response_scheme;
  TrialCounts counts;
};

struct Report {
  std::vector<ConditionSummary> conditions;
  std::vector<ComparisonSummary> comparisons;
  std::vector<SessionSummary> sessions;  // those used, in folder order
  std::vector<LeftOut> left_out;         // what was not used whole, and why
  std::vector<std::string> files;        // write_report: the files it wrote into `out`, in order
};

// The per-condition summaries of every session under `dir`, as write_report finds them, with
// nothing written (and no plots drawn). Throws as write_report.
Report summarise_study(const std::filesystem::path& dir, const ReportOptions& options = {});

// Reads every session under `dir` (DIR/<study>/<participant>/<session>/), writes report.md,
// report.json, trials.csv and PNGs into `out`, and returns the summaries. Throws
// std::runtime_error when there are no sessions, or (unless forced) naming the file and line of
// the first session that does not verify.
Report write_report(const std::filesystem::path& dir, const std::filesystem::path& out,
                                           const ReportOptions& options = {});

}  // namespace ballistic::experiment
