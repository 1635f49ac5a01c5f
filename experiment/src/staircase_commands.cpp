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

namespace ballistic::cli {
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
    std::string rule = "1-up-2-down", steps = "0.1", up_steps, down_steps, step_type = "lin", observer;
    double start = NAN, min = -INFINITY, max = INFINITY;
    int reversals = 12, trials = 0, discard = 4, last = 0, runs = 1000;
    std::uint64_t seed = 1;
    bool json = false, initial = false;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("--rule", a->rule, "N-down-M-up or M-up-N-down")->capture_default_str();
  cmd->add_option("--start", a->start, "First level")->required();
  cmd->add_option("--steps", a->steps, "Step sizes by reversal count, comma-separated")->capture_default_str();
  cmd->add_option("--up-step", a->up_steps, "Separate up step(s), comma-separated (replace --steps upwards)");
  cmd->add_option("--down-step", a->down_steps, "Separate down step(s), comma-separated (replace --steps downwards)");
  cmd->add_option("--step-type", a->step_type, "lin, log or db")->capture_default_str();
  cmd->add_option("--min", a->min, "Lowest level");
  cmd->add_option("--max", a->max, "Highest level");
  cmd->add_option("--reversals", a->reversals, "Stop after this many reversals (0: no limit)")->capture_default_str();
  cmd->add_option("--trials", a->trials, "Stop after this many trials (0: no limit)")->capture_default_str();
  cmd->add_option("--discard", a->discard, "Reversals left out of the estimate")->capture_default_str();
  cmd->add_option("--last", a->last, "Average only the last k reversals (0: all after --discard)")->capture_default_str();
  cmd->add_flag("--initial-1up1down", a->initial, "1-up/1-down until the first reversal");
  cmd->add_option("--observer", a->observer, "e.g. cumnorm:alpha=0.5,beta=0.2,gamma=0.5,lambda=0.02 or sdt2afc:alpha=0.1,beta=1")->required();
  cmd->add_option("--runs", a->runs, "Simulated staircases")->capture_default_str();
  cmd->add_option("--seed", a->seed, "Seed")->capture_default_str();
  cmd->add_flag("--json", a->json, "Print one JSON object");
  cmd->callback([a] {
    using namespace ballistic::staircase;
    StaircaseConfig c;
    try {
      c.rule = parse_rule(a->rule);
      c.step_type = parse_step_type(a->step_type);
    } catch (const std::invalid_argument& e) {
      throw CommandError(e.what());
    }
    c.start = a->start;
    c.steps = parse_list("--steps", a->steps);
    if (!a->up_steps.empty()) c.up_steps = parse_list("--up-step", a->up_steps);
    if (!a->down_steps.empty()) c.down_steps = parse_list("--down-step", a->down_steps);
    c.min_level = a->min;
    c.max_level = a->max;
    c.initial_one_up_one_down = a->initial;
    c.max_reversals = a->reversals;
    c.max_trials = a->trials;
    c.termination = a->reversals > 0 && a->trials > 0 ? Termination::Either
                    : a->trials > 0                  ? Termination::Trials
                                                     : Termination::Reversals;
    c.discard_reversals = a->discard;
    c.estimate_reversals = a->last;
    const Observer observer = parse_observer(a->observer);
    SimulationOptions options;
    options.runs = a->runs;
    options.seed = a->seed;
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
    std::printf("%.1f trials per run, %.1f at a bound; positive rate after reversal 4: %.4f; %.3g trials/s\n", s.mean_trials,
                s.mean_trials_at_bound, s.positive_rate, rate);
    if (s.unfinished_runs) std::printf("warning: %d runs did not finish\n", s.unfinished_runs);
  });
}

}  // namespace ballistic::cli
