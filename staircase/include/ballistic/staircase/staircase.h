// Levitt (1971) transformed up-down staircases.
//
// A staircase presents a level, hears a response, and moves the level: down (harder) after
// `rule.down` consecutive positive responses, up (easier) after `rule.up` consecutive negative
// ones, counting consecutive responses as Levitt does (a step resets both counts). "Positive"
// is the response that makes the task harder: correct in two-interval forced choice, "error
// seen" in yes/no. Levels are in the level's own units (m/s, m/s^2); steps are in linear units,
// log10 units (level * 10^step) or decibels (level * 10^(step/20)).
//
//   StaircaseConfig c;
//   c.rule = {3, 1};                    // 3-down 1-up
//   c.start = 0.4;  c.steps = {0.08, 0.04, 0.02};
//   Staircase s(c);
//   while (!s.finished()) s.update(respond(s.level()));
//   Estimate e = s.estimate();
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

namespace ballistic::staircase {

enum class StepType { Linear, Log10, Decibel };
std::string_view step_type_name(StepType t);   // "lin", "log", "db"
StepType parse_step_type(std::string_view s);  // throws std::invalid_argument

struct Rule {
  int down = 2;  // consecutive positive responses for a step down
  int up = 1;    // consecutive negative responses for a step up
  friend bool operator==(const Rule&, const Rule&) = default;
};
// "3-down-1-up" and "1-up-3-down" name the same rule. Throws std::invalid_argument.
Rule parse_rule(std::string_view s);
std::string rule_name(const Rule& r);  // "1-up-3-down"

enum class Termination { Reversals, Trials, Either, Both };
std::string_view termination_name(Termination t);  // "reversals", "trials", "either", "both"
Termination parse_termination(std::string_view s);
// The rule for limits given as counts (0: no limit): Either when both are set, else the one
// that is (Reversals when neither is).
Termination termination_for(int max_reversals, int max_trials);

// Down/up step ratios recommended by Garcia-Perez (1998) for 1- to 4-down/1-up staircases.
double garcia_perez_ratio(int down);  // 0.2845, 0.5488, 0.7393, 0.8415; throws outside 1-4

struct StaircaseConfig {
  Rule rule;
  double start = 1.0;                  // first level
  // Step sizes, indexed by the number of reversals so far (the last repeats). `down_steps`
  // and `up_steps`, when not empty, replace `steps` for that direction.
  std::vector<double> steps = {0.1};
  std::vector<double> down_steps, up_steps;
  StepType step_type = StepType::Linear;
  double min_level = -std::numeric_limits<double>::infinity();  // levels are clamped to the bounds
  double max_level = std::numeric_limits<double>::infinity();
  bool initial_one_up_one_down = false;  // 1-up/1-down until the first reversal
  int max_reversals = 12;                // 0: no limit by reversals
  int max_trials = 0;                    // 0: no limit by trials
  Termination termination = Termination::Reversals;
  int discard_reversals = 4;             // estimates skip the first ones ...
  int estimate_reversals = 0;            // ... and average the last k of the rest (0: all)

  // Throws std::invalid_argument naming the first bad field.
  void validate() const;
};

struct Estimate {
  double mean = std::numeric_limits<double>::quiet_NaN();  // level units (geometric for log/dB steps)
  double sd = std::numeric_limits<double>::quiet_NaN();    // of the levels used, level units
  int count = 0;                                           // reversals used
  bool valid() const { return count > 0; }
};

struct Trial {
  double level;
  bool positive;
  friend bool operator==(const Trial&, const Trial&) = default;
};

class Staircase {
 public:
  explicit Staircase(StaircaseConfig config);  // validates

  double level() const { return level_; }      // the level to present next
  void update(bool positive);                  // records the response at level() and moves
  bool finished() const;

  int trials() const { return static_cast<int>(history_.size()); }
  int reversals() const { return static_cast<int>(reversal_levels_.size()); }
  int trials_at_bound() const { return trials_at_bound_; }  // presented at min or max: range too narrow?
  const std::vector<double>& reversal_levels() const { return reversal_levels_; }
  // The trial (an index into history()) whose response made each reversal.
  const std::vector<int>& reversal_trials() const { return reversal_trials_; }
  const std::vector<Trial>& history() const { return history_; }
  const StaircaseConfig& config() const { return config_; }

  // Mean of the reversal levels after the first `discard_reversals`, the last
  // `estimate_reversals` of them; valid() is false while there are none.
  Estimate estimate() const;
  // Probability of a positive response that the rule and the final steps converge on.
  double target_probability() const;

  // The whole state as JSON, and back: restoring and continuing gives the same levels as an
  // uninterrupted run. Throws std::invalid_argument on malformed JSON.
  std::string to_json() const;
  static Staircase from_json(std::string_view json);
  // Rebuilds a staircase by replaying (level, response) pairs; throws std::invalid_argument if a
  // level is not the one the staircase would have presented.
  static Staircase replay(StaircaseConfig config, const std::vector<Trial>& history);

  friend bool operator==(const Staircase& a, const Staircase& b);

 private:
  double step_size(int direction) const;
  double to_internal(double level) const;
  double from_internal(double x) const;

  StaircaseConfig config_;
  double level_;
  int positives_ = 0, negatives_ = 0;  // consecutive counts
  int last_direction_ = 0;             // -1 down, +1 up, 0 none yet
  bool initial_phase_;
  int trials_at_bound_ = 0;
  std::vector<double> reversal_levels_;
  std::vector<int> reversal_trials_;
  std::vector<Trial> history_;
};

// Convergence point of an n-down/m-up rule with down and up steps d and u: the probability p of
// a positive response at which a down-run (n positives in a row) times d balances an up-run
// (m negatives in a row) times u. For m = 1 this is p^n = u / (u + d) (Levitt: 0.5^(1/n) for equal
// steps; Kaernbach's weighted 1-up/1-down: u / (u + d)).
double target_probability(const Rule& rule, double down_step, double up_step);

}  // namespace ballistic::staircase
