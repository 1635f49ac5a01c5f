#include "ballistic/staircase/simulation.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

#include "ballistic/core/random.h"

namespace ballistic::staircase {

SimulationSummary simulate(const StaircaseConfig& config, const Observer& observer, const SimulationOptions& options) {
  config.validate();
  if (options.runs <= 0) throw std::invalid_argument("simulation runs: must be positive");
  if (options.max_trials_per_run <= 0) throw std::invalid_argument("simulation max_trials_per_run: must be positive");
  SimulationSummary out;
  const Staircase prototype(config);
  out.target_p = prototype.target_probability();
  // Search range for the true level: the bounds, or a wide bracket around the start.
  const bool positive_only = config.step_type != StepType::Linear;
  double lo = std::isfinite(config.min_level) ? config.min_level : (positive_only ? 0.0 : config.start - 1e3 * (std::abs(config.start) + 1));
  double hi = std::isfinite(config.max_level) ? config.max_level : config.start + 1e3 * (std::abs(config.start) + 1);
  if (positive_only && lo <= 0) lo = 1e-12;
  out.true_level = observer.level_for(out.target_p, lo, hi);

  double sum = 0, sum2 = 0, trials = 0, at_bound = 0;
  long long counted = 0, positives = 0;
  for (int run = 0; run < options.runs; ++run) {
    std::mt19937_64 rng(core::derive_seed(options.seed, {static_cast<std::uint64_t>(run)}));
    Staircase s(config);
    while (!s.finished() && s.trials() < options.max_trials_per_run) {
      const bool counting = s.reversals() >= options.count_after_reversal;
      const bool r = observer.respond(s.level(), rng).positive;
      if (counting) { ++counted; positives += r; }
      s.update(r);
    }
    if (!s.finished()) ++out.unfinished_runs;
    trials += s.trials();
    at_bound += s.trials_at_bound();
    const Estimate e = s.estimate();
    if (e.valid()) {
      ++out.valid_runs;
      sum += e.mean;
      sum2 += e.mean * e.mean;
    }
  }
  out.runs = options.runs;
  out.total_trials = static_cast<long long>(trials);
  out.mean_trials = trials / options.runs;
  out.mean_trials_at_bound = at_bound / options.runs;
  out.positive_rate = counted ? static_cast<double>(positives) / counted : NAN;
  if (out.valid_runs > 0) {
    out.mean_estimate = sum / out.valid_runs;
    out.sd_estimate = out.valid_runs > 1 ? std::sqrt(std::max(0.0, (sum2 - sum * sum / out.valid_runs) / (out.valid_runs - 1))) : 0.0;
  } else {
    out.mean_estimate = out.sd_estimate = NAN;
  }
  return out;
}

std::vector<BudgetSummary> simulate_budgets(const ControllerConfig& config, const Observer& observer, double true_level,
                                            const std::vector<int>& budgets, const SimulationOptions& options) {
  return simulate_budgets(config, observer, true_level, budgets, options, [](const Controller& c, const std::vector<SimulatedTrial>&) {
    const double t = c.threshold();
    return std::isnan(t) ? c.level() : t;
  });
}

std::vector<BudgetSummary> simulate_budgets(const ControllerConfig& config, const Observer& observer, double true_level,
                                            const std::vector<int>& budgets, const SimulationOptions& options,
                                            const RunEstimator& estimate) {
  if (budgets.empty() || !std::is_sorted(budgets.begin(), budgets.end()) || budgets.front() < 1)
    throw std::invalid_argument("simulation budgets: give ascending trial counts >= 1");
  if (options.runs <= 0) throw std::invalid_argument("simulation runs: must be positive");
  if (!(options.catch_proportion >= 0 && options.catch_proportion < 1))
    throw std::invalid_argument("simulation catch_proportion: must lie in [0, 1)");
  const Controller prototype(config);
  std::vector<double> sum(budgets.size()), sum2(budgets.size());
  std::vector<int> count(budgets.size());
  std::vector<SimulatedTrial> trials;
  for (int run = 0; run < options.runs; ++run) {
    std::mt19937_64 rng(core::derive_seed(options.seed, {static_cast<std::uint64_t>(run)}));
    Controller c = prototype;
    trials.clear();
    for (std::size_t b = 0; b < budgets.size(); ++b) {
      while (c.trials() < budgets[b] && !c.finished()) {
        if (options.catch_proportion > 0 && core::uniform_unit(rng) < options.catch_proportion) {
          const bool r = observer.respond(0.0, rng).positive;
          c.observe(0.0, r);
          trials.push_back({0.0, r, true});
          continue;
        }
        const double level = c.level();
        const bool r = observer.respond(level, rng).positive;
        c.update(r);
        trials.push_back({level, r, false});
      }
      const double e = estimate(c, trials) - true_level;
      if (std::isnan(e)) continue;
      sum[b] += e;
      sum2[b] += e * e;
      ++count[b];
    }
  }
  std::vector<BudgetSummary> out;
  for (std::size_t b = 0; b < budgets.size(); ++b) {
    BudgetSummary s;
    s.trials = budgets[b];
    s.runs = count[b];
    s.bias = count[b] ? sum[b] / count[b] : NAN;
    s.rmse = count[b] ? std::sqrt(sum2[b] / count[b]) : NAN;
    s.sd = std::sqrt(std::max(0.0, s.rmse * s.rmse - s.bias * s.bias));
    out.push_back(s);
  }
  return out;
}

}  // namespace ballistic::staircase
