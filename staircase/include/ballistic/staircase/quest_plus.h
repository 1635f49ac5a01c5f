// QUEST+ (Watson 2017): Bayesian adaptive testing over a grid of psychometric-function
// parameters. Each trial presents the stimulus that minimises the expected entropy of the
// posterior over all parameters; each response multiplies the posterior by its likelihood.
//
//   QuestPlusConfig c;
//   c.stimuli = grid(0.05, 2.0, 40);         // levels that may be presented
//   c.threshold.values = grid(0.1, 1.5, 20);
//   c.slope.values = grid(1.0, 6.0, 20);
//   c.lapse.values = {0.0, 0.02, 0.04};
//   c.max_trials = 32;
//   QuestPlus q(c);
//   while (!q.finished()) q.update(respond(q.level()));
//   QuestEstimate e = q.estimate();          // posterior means, modes and SDs
//
// Speed by construction: the likelihood of a positive response and the conditional entropy of
// the response are tabulated once per (stimulus, parameter cell). A trial then costs two dot
// products per stimulus and two logarithms per stimulus, and allocates nothing: the expected
// entropy of stimulus s is H(posterior) + sum_cells p(cell) h(s, cell) - H_binary(P(positive | s)).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include "ballistic/core/constants.h"
#include "ballistic/core/psychometric.h"

namespace ballistic::staircase {

// The model of P(positive | x) over four parameters, in the posterior's axis order, is one of
// core's families (core/psychometric.h, the same formulas the fits use):
//   a sigmoid family (weibull, cumnorm, logistic, gumbel): threshold alpha, slope beta, guess
//             gamma, lapse delta: gamma + (1 - gamma - delta) F(x; alpha, beta). The Weibull as the
//             questplus package defines it: on the linear scale F = 1 - exp(-(x / t)^beta); log10:
//             1 - exp(-10^(beta (x - t))); dB: 1 - exp(-10^(beta (x - t) / 20)) (x and t in log10 units
//             or dB; the Gumbel of scale 1 / (beta ln 10), or 20 / (beta ln 10)).
//   sdt-linear the paper's yes/no model ("sdt-line"): intercept a, slope b (d' per level unit),
//             criterion c, lapse: d'(x) = max(0, a + b |x|) (0 at x = 0), P("error") = lapse / 2 +
//             (1 - lapse) Phi(d' - c); core's sdt-linear with alpha = 1 / b, beta = a.
// The power-law sdt family is not a QUEST+ model.
core::Family parse_quest_family(std::string_view s);  // a family's name, or "sdt-line"; throws std::invalid_argument

enum class WeibullScale { Linear, Log10, Decibel };
std::string_view weibull_scale_name(WeibullScale s);   // "linear", "log10", "dB"
WeibullScale parse_weibull_scale(std::string_view s);  // throws std::invalid_argument

// MinEntropy: the stimulus of least expected entropy (the lowest index among equals).
// MinNEntropy: one of the `best_n` least, drawn from the controller's seeded generator, never the
// stimulus presented on each of the last `max_repeats` trials (questplus' "min_n_entropy").
// MinVariance: the stimulus of least expected posterior variance of the target level (the
// threshold the estimate reports), not of the entropy over every parameter: trials go where
// they tell the threshold, the slope and other parameters only as far as it needs them.
enum class QuestSelection { MinEntropy, MinNEntropy, MinVariance };
std::string_view quest_selection_name(QuestSelection s);   // "min-entropy", "min-n-entropy", "min-variance"
QuestSelection parse_quest_selection(std::string_view s);  // throws std::invalid_argument

// One parameter's grid and its prior (empty: uniform; else one weight >= 0 per value, any scale).
struct ParameterGrid {
  std::vector<double> values;
  std::vector<double> prior;
};

// `count` evenly spaced values from `first` to `last` inclusive (count 1: first alone).
std::vector<double> linear_grid(double first, double last, int count);

struct QuestPlusConfig {
  core::Family family = core::Family::Weibull;
  WeibullScale scale = WeibullScale::Linear;  // weibull only
  std::vector<double> stimuli;                // levels that may be presented, ascending
  // The four axes. For sdt-linear, `threshold` holds the intercepts a and `guess` the criteria c.
  ParameterGrid threshold, slope;
  ParameterGrid guess{{0.5}, {}};  // 2AFC: 0.5 alone
  ParameterGrid lapse{{0.02}, {}};
  // The level the estimate reports: where P(positive) = target_probability (weibull, cumnorm,
  // logistic, gumbel), or where d' = target_dprime (sdt-linear). Every cell must reach it.
  double target_probability = 0.794;
  double target_dprime = core::kPaperTargetDprime;
  QuestSelection selection = QuestSelection::MinEntropy;
  int best_n = 3, max_repeats = 2;  // MinNEntropy
  std::uint64_t seed = 1;           // MinNEntropy's draws
  int max_trials = 0;               // 0: no limit by trials
  double stop_sd = 0;               // > 0: finished once the target level's posterior SD is below this
  int min_trials = 0;               // ... and at least this many trials were presented
  // Threads for the selection: 1, or 2 to split the stimuli over a second thread on grids of at
  // least 2^20 (stimulus, cell) pairs (smaller grids gain nothing from it).
  int threads = 1;

  // Throws std::invalid_argument naming the first bad field.
  void validate() const;
  std::array<const ParameterGrid*, 4> axes() const { return {&threshold, &slope, &guess, &lapse}; }
};

// The names of a model's four axes, in order: {"threshold", "slope", "guess", "lapse"} or
// {"intercept", "slope", "criterion", "lapse"}.
std::array<std::string_view, 4> quest_parameter_names(core::Family family);

struct PosteriorSummary {
  double mean = 0, mode = 0, sd = 0;  // mode: the value at the posterior's largest cell
};

struct QuestEstimate {
  std::array<PosteriorSummary, 4> parameters;  // in quest_parameter_names order
  PosteriorSummary level;                      // the level at the target (level units)
  double entropy = 0;                          // of the posterior, nats
};

// One response the posterior has taken in: at the controller's own level (presented), or an
// observation from elsewhere (a yes/no catch trial at level 0, say), which does not count as a trial.
struct QuestObservation {
  double level;
  bool positive;
  bool presented;
  friend bool operator==(const QuestObservation&, const QuestObservation&) = default;
};

class QuestPlus {
 public:
  explicit QuestPlus(QuestPlusConfig config);  // validates; tabulates the likelihoods

  double level() const { return config_.stimuli[next_]; }  // the stimulus to present next
  int level_index() const { return next_; }
  // The response at level(): updates the posterior and chooses the next stimulus.
  void update(bool positive);
  // A response at any level >= 0 that the controller did not choose (not counted as a trial).
  // Throws std::domain_error, changing nothing, when no cell of the grid allows the response.
  void observe(double level, bool positive);
  bool finished() const;

  int trials() const { return trials_; }  // presented ones
  const std::vector<QuestObservation>& history() const { return history_; }
  const QuestPlusConfig& config() const { return config_; }

  // The posterior, one weight per cell, summing to 1; cell (i0, i1, i2, i3) of the four axes is
  // at ((i0 * n1 + i1) * n2 + i2) * n3 + i3.
  const std::vector<double>& posterior() const { return posterior_; }
  // Expected entropy (nats) of the posterior after presenting each stimulus, for the current posterior.
  std::vector<double> expected_entropies() const;
  // Expected posterior variance of the target level after presenting each stimulus (level units^2).
  std::vector<double> expected_level_variances() const;
  double entropy() const;  // of the posterior, nats
  QuestEstimate estimate() const;
  // P(positive | x) of one cell; the model's formula, also off the stimulus grid.
  double probability(double x, const std::array<double, 4>& cell) const;

  // The whole state as JSON (config and history), and back: restoring and continuing gives the
  // same levels as an uninterrupted run. Throws std::invalid_argument on malformed JSON.
  std::string to_json() const;
  static QuestPlus from_json(std::string_view json);
  // Rebuilds a controller by replaying its history; throws std::invalid_argument if a presented
  // level is not the one it would have chosen.
  static QuestPlus replay(QuestPlusConfig config, const std::vector<QuestObservation>& history);

  friend bool operator==(const QuestPlus& a, const QuestPlus& b) {
    return a.history_ == b.history_ && a.next_ == b.next_ && a.posterior_ == b.posterior_;
  }

 private:
  void take(double level, int stimulus_index, bool positive, bool presented);  // stimulus_index -1: off the grid
  void choose_next();
  void score_stimuli(int first, int last);
  void entropy_scores(int first, int last, double* out) const;
  void variance_scores(int first, int last, double* out) const;
  void summarise_target();
  std::array<double, 4> cell_values(const std::array<int, 4>& index) const;

  QuestPlusConfig config_;
  std::array<int, 4> sizes_{};
  int cells_ = 0;
  // Tabulated once and shared by copies (they never change): a copy costs one posterior.
  struct Tables {
    std::vector<double> positive;      // P(positive | stimulus, cell), stimulus-major
    std::vector<double> negative;      // P(negative | stimulus, cell), without the cancellation of 1 - positive
    std::vector<double> conditional;   // -sum_r P(r) log P(r) per (stimulus, cell), stimulus-major
    std::vector<double> target_level;  // per cell
  };
  std::shared_ptr<const Tables> tables_;
  std::vector<double> posterior_;
  std::vector<double> weighted_target_;  // posterior times target level, per cell
  std::vector<double> off_grid_;         // observe()'s likelihoods at a level off the grid, per cell
  std::vector<double> scores_;       // per stimulus, the selection's scratch
  std::vector<int> order_;           // MinNEntropy's scratch
  std::mt19937_64 rng_;
  int next_ = 0;
  int trials_ = 0;
  int last_presented_ = -1, repeat_count_ = 0;  // the last presented stimulus, and how many times in a row
  double target_mean_ = 0, target_sq_mean_ = 0, target_sd_ = 0;  // of the target level
  std::vector<QuestObservation> history_;
};

}  // namespace ballistic::staircase
