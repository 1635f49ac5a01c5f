// check-design: simulated studies of a config against its [check] tolerances, for a lab's CI.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <memory>

#include <nlohmann/json.hpp>

#include "ballistic/experiment/commands.h"
#include "cli_checks.h"
#include "ballistic/experiment/design_check.h"
#include "formatting.h"

namespace ballistic::experiment {
namespace {


nlohmann::json check_json(const DesignCheck& d) {
  nlohmann::json conditions = nlohmann::json::array();
  for (const ConditionCheck& c : d.conditions)
    conditions.push_back({{"id", c.id},
                          {"unit", c.unit},
                          {"truth", c.has_truth ? nlohmann::json(c.truth) : nlohmann::json(nullptr)},
                          {"mean", number_or_null(c.mean)},
                          {"bias", number_or_null(c.bias)},
                          {"sd", number_or_null(c.sd)},
                          {"coverage", number_or_null(c.coverage)},
                          {"mean_trials", c.mean_trials},
                          {"fitted", c.fitted},
                          {"failures", c.failures}});
  nlohmann::json comparisons = nlohmann::json::array();
  for (const ComparisonCheck& c : d.comparisons)
    comparisons.push_back({{"a", c.a},
                           {"b", c.b},
                           {"planted_ratio", number_or_null(c.truth)},
                           {"mean_ratio", number_or_null(c.mean_ratio)},
                           {"power", number_or_null(c.power)},
                           {"ratio_coverage", number_or_null(c.ratio_coverage)},
                           {"tested", c.tested}});
  return {{"studies", d.studies},       {"participants", d.participants}, {"ok", d.ok()},
          {"tolerances_set", d.tolerances_set}, {"conditions", conditions},   {"comparisons", comparisons}};
}

void print_table(const DesignCheck& d) {
  std::printf("%d studies of %d participants\n", d.studies, d.participants);
  std::printf("%-10s %10s %10s %10s %9s %9s %14s  %s\n", "condition", "planted", "mean", "bias", "sd", "coverage", "trials/person", "");
  for (const ConditionCheck& c : d.conditions)
    std::printf("%-10s %10.4g %10.4g %+10.3g %9.3g %9.2f %14.1f  %s\n", c.id.c_str(), c.has_truth ? c.truth : NAN, c.mean, c.bias, c.sd,
                c.coverage, c.mean_trials, !c.failures.empty() ? "FAILS" : d.tolerances_set ? "ok" : "no tolerances set");
  if (!d.tolerances_set) std::printf("no [check] tolerances are set, so nothing was checked: give max_bias, max_sd or min_coverage\n");
  if (d.comparisons.empty()) return;
  std::printf("\n%-32s %13s %10s %7s %15s\n", "comparison (b / a)", "planted ratio", "mean ratio", "power", "ratio coverage");
  for (const ComparisonCheck& c : d.comparisons)
    std::printf("%-32s %13.3g %10.3g %7.2f %15.2f\n", (c.b + " / " + c.a).c_str(), c.truth, c.mean_ratio, c.power, c.ratio_coverage);
  std::printf("power: the share of studies with p (thresholds) < 0.05; ratio coverage: of 95 %% ratio intervals holding the planted ratio\n");
}

}  // namespace

void add_design_commands(CLI::App& app) {
  auto* cmd = app.add_subcommand("check-design", "Simulate whole studies of a config and check its thresholds against [check] tolerances");
  struct Args {
    std::string config;
    DesignCheckOptions options;
    long long seed = -1;
    bool json = false;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("CONFIG", a->config, "Study config (TOML)")->required();
  cmd->add_option("--studies", a->options.studies, "Simulated studies")->capture_default_str()->check(CLI::Range(2, 100000));
  cmd->add_option("--participants", a->options.participants, "Participants per study")->capture_default_str()->check(CLI::Range(1, 10000));
  cmd->add_option("--seed", a->seed, "Seed of the studies (default: the config's)")->check(seed_range());
  cmd->add_option("--bootstrap", a->options.bootstrap, "Bootstrap samples per group interval")->capture_default_str()->check(CLI::Range(20, 100000));
  cmd->add_option("--threads", a->options.threads, "Studies run side by side")->capture_default_str()->check(CLI::Range(1, 64));
  cmd->add_flag("--json", a->json, "Print one JSON object");
  cmd->callback([a] {
    StudyConfig c;
    try {
      c = load_config(a->config);
    } catch (const ConfigError& e) {
      throw CommandError(e.what());
    }
    DesignCheckOptions o = a->options;
    o.seed = a->seed >= 0 ? static_cast<std::uint64_t>(a->seed) : c.seed;
    const bool tty = ::isatty(STDERR_FILENO);
    o.on_study = [&](int done) {
      if (tty) std::fprintf(stderr, "\r%d/%d studies", done, o.studies);
    };
    const DesignCheck d = check_design(c, load_sources(c), o);
    if (tty) std::fprintf(stderr, "\n");
    if (a->json) std::printf("%s\n", check_json(d).dump(2).c_str());
    else print_table(d);
    std::string failures;
    for (const ConditionCheck& k : d.conditions)
      for (const std::string& f : k.failures) failures += (failures.empty() ? "" : "; ") + k.id + ": " + f;
    if (!failures.empty()) throw CommandError(a->config + ": the design misses its [check] tolerances: " + failures);
  });
}

}  // namespace ballistic::experiment
