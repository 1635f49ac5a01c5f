// staircase-sim: Monte Carlo runs of a staircase against a simulated observer.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "ballistic/experiment/commands.h"
#include "ballistic/staircase/simulation.h"

namespace ballistic::experiment {
namespace {

std::vector<double> parse_list(const std::string& field, const std::string& text) {
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    std::size_t used = 0;
    double v = 0;
    try { v = std::stod(item, &used); } catch (const std::exception&) { used = 0; }
    if (used == 0 || used != item.size() || !std::isfinite(v))
      throw CommandError(field + ": '" + item + "' is not a number");
    out.push_back(v);
  }
  if (out.empty()) throw CommandError(field + ": give at least one number");
  return out;
}

}  // namespace

void add_staircase_commands(CLI::App& app) {
  auto* cmd = app.add_subcommand("staircase-sim", "Run simulated staircases against an observer and summarise convergence");
  struct Args {
    staircase::StaircaseConfig config;
    staircase::SimulationOptions options;
    std::string rule = staircase::rule_name(staircase::StaircaseConfig{}.rule), steps, up_steps, down_steps, observer;
    std::string step_type{staircase::step_type_name(staircase::StaircaseConfig{}.step_type)};
    bool json = false;
  };
  auto a = std::make_shared<Args>();
  staircase::StaircaseConfig& c = a->config;
  cmd->add_option("--rule", a->rule, "N-down-M-up or M-up-N-down")->capture_default_str();
  cmd->add_option("--start", c.start, "First level")->required();
  cmd->add_option("--steps", a->steps, "Step sizes by reversal count, comma-separated (default: the library's, 0.1)");
  cmd->add_option("--up-step", a->up_steps, "Separate up step(s), comma-separated (replace --steps upwards)");
  cmd->add_option("--down-step", a->down_steps, "Separate down step(s), comma-separated (replace --steps downwards)");
  cmd->add_option("--step-type", a->step_type, "lin, log or db")->capture_default_str();
  cmd->add_option("--min", c.min_level, "Lowest level");
  cmd->add_option("--max", c.max_level, "Highest level");
  cmd->add_option("--reversals", c.max_reversals, "Stop after this many reversals (0: no limit)")->capture_default_str();
  cmd->add_option("--trials", c.max_trials, "Stop after this many trials (0: no limit)")->capture_default_str();
  cmd->add_option("--discard", c.discard_reversals, "Reversals left out of the estimate")->capture_default_str();
  cmd->add_option("--last", c.estimate_reversals, "Average only the last k reversals (0: all after --discard)")->capture_default_str();
  cmd->add_flag("--initial-1up1down", c.initial_one_up_one_down, "1-up/1-down until the first reversal");
  cmd->add_option("--observer", a->observer, "e.g. cumnorm:alpha=0.5,beta=0.2,gamma=0.5,lambda=0.02 or sdt2afc:alpha=0.1,beta=1")->required();
  cmd->add_option("--runs", a->options.runs, "Simulated staircases")->capture_default_str();
  cmd->add_option("--seed", a->options.seed, "Seed")->capture_default_str();
  cmd->add_flag("--json", a->json, "Print one JSON object");
  cmd->callback([a] {
    using namespace ballistic::staircase;
    StaircaseConfig c = a->config;
    try {
      c.rule = parse_rule(a->rule);
      c.step_type = parse_step_type(a->step_type);
    } catch (const std::invalid_argument& e) {
      throw CommandError(e.what());
    }
    if (!a->steps.empty()) c.steps = parse_list("--steps", a->steps);
    if (!a->up_steps.empty()) c.up_steps = parse_list("--up-step", a->up_steps);
    if (!a->down_steps.empty()) c.down_steps = parse_list("--down-step", a->down_steps);
    c.termination = termination_for(c.max_reversals, c.max_trials);
    const Observer observer = parse_observer(a->observer);
    const SimulationOptions& options = a->options;
    const auto t0 = std::chrono::steady_clock::now();
    const SimulationSummary s = simulate(c, observer, options);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double rate = seconds > 0 ? s.total_trials / seconds : 0.0;
    const nlohmann::json j{{"rule", rule_name(c.rule)},          {"target_p", s.target_p},
                           {"true_level", s.true_level},         {"mean_estimate", s.mean_estimate},
                           {"sd_estimate", s.sd_estimate},       {"mean_trials", s.mean_trials},
                           {"positive_rate", s.positive_rate},   {"mean_trials_at_bound", s.mean_trials_at_bound},
                           {"runs", s.runs},                     {"valid_runs", s.valid_runs},
                           {"unfinished_runs", s.unfinished_runs}, {"trials_per_second", rate}};
    if (a->json) {
      std::printf("%s\n", j.dump(2).c_str());
      return;
    }
    std::printf("%s, %d runs: target p %.4f at true level %.5g\n", rule_name(c.rule).c_str(), s.runs, s.target_p, s.true_level);
    std::printf("estimate %.5g (sd %.3g over %d runs with an estimate), bias %+.3g\n", s.mean_estimate, s.sd_estimate,
                s.valid_runs, s.mean_estimate - s.true_level);
    std::printf("%.1f trials per run, %.1f at a bound; positive rate after reversal %d: %.4f; %.3g trials/s\n", s.mean_trials,
                s.mean_trials_at_bound, options.count_after_reversal, s.positive_rate, rate);
    if (s.unfinished_runs) std::printf("warning: %d runs did not finish\n", s.unfinished_runs);
  });
}

}  // namespace ballistic::experiment
