// Monte Carlo runs of one staircase against a simulated observer: how well a rule, its steps and
// its stopping point recover a threshold, before anyone sits down.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "ballistic/staircase/controller.h"

#include "ballistic/staircase/observer.h"
#include "ballistic/staircase/staircase.h"

namespace ballistic::staircase {

struct SimulationOptions {
  int runs = 1000;
  std::uint64_t seed = 1;          // run i draws from its own generator, seeded from (seed, i)
  int count_after_reversal = 4;    // positive-response rate counted after this many reversals
  int max_trials_per_run = 100000; // a run that has not finished by then counts as unfinished
  // simulate_budgets, yes/no: this share of trials are catch trials (level 0), answered by the
  // observer and handed to Controller::observe; they do not count towards a budget.
  double catch_proportion = 0.0;
};

struct SimulationSummary {
  double target_p = 0;        // what the rule and final steps converge on
  double true_level = 0;      // where the observer's P(positive) equals target_p
  double mean_estimate = 0;   // over runs with a valid estimate
  double sd_estimate = 0;
  double mean_trials = 0;
  double positive_rate = 0;   // of all responses after count_after_reversal reversals
  double mean_trials_at_bound = 0;
  int runs = 0;
  int valid_runs = 0;         // with an estimate
  int unfinished_runs = 0;
  long long total_trials = 0;
};

// Throws std::invalid_argument for a bad config or options, std::domain_error when the
// observer never reaches target_p between the bounds (or, unbounded, near the start).
SimulationSummary simulate(const StaircaseConfig& config, const Observer& observer, const SimulationOptions& options = {});

// How close a method's threshold estimate comes to the true level after a number of trials.
struct BudgetSummary {
  int trials = 0;                 // the budget: presented trials, catch trials not counted
  double bias = 0, sd = 0, rmse = 0;  // of the estimates less the true level, level units
  int runs = 0;                   // with an estimate at this budget
};

// Runs `options.runs` fresh controllers of `config` against `observer`, each up to the largest
// budget (a controller that finishes sooner keeps its last estimate), and summarises
// Controller::threshold() against `true_level` at every budget. A staircase without a reversal
// yet is read at its current level. Run i draws from its own generator, seeded from (seed, i), so
// two methods meet the same observer draws only by chance: compare over many runs.
// Throws std::invalid_argument for bad budgets or options.
std::vector<BudgetSummary> simulate_budgets(const ControllerConfig& config, const Observer& observer, double true_level,
                                            const std::vector<int>& budgets, const SimulationOptions& options = {});

// One trial of a simulated run: at the controller's level, or a catch trial at level 0.
struct SimulatedTrial {
  double level;
  bool positive;
  bool catch_trial;
};
// A run's threshold estimate from its controller and its trials so far (how a study's analysis
// would read them); NaN leaves the run out of that budget.
using RunEstimator = std::function<double(const Controller&, const std::vector<SimulatedTrial>&)>;
// As above, with `estimate` in place of Controller::threshold().
std::vector<BudgetSummary> simulate_budgets(const ControllerConfig& config, const Observer& observer, double true_level,
                                            const std::vector<int>& budgets, const SimulationOptions& options,
                                            const RunEstimator& estimate);

}  // namespace ballistic::staircase
