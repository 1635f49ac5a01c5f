// check-design: simulated studies of a config against its [check] tolerances, for a lab's CI.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "ballistic/experiment/commands.h"
#include "cli_checks.h"
#include "ballistic/experiment/design_check.h"
#include "drawing.h"
#include "formatting.h"
#include "report_parts.h"

namespace ballistic::experiment {
namespace {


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


// The check's table or JSON, and CommandError naming every tolerance missed.
void finish(const std::string& config, const DesignCheck& d, bool as_json) {
  if (as_json) std::printf("%s\n", design_check_json(d).c_str());
  else print_table(d);
  std::vector<std::string> failures;
  for (const ConditionCheck& k : d.conditions)
    for (const std::string& f : k.failures) failures.push_back(k.id + ": " + f);
  if (!failures.empty()) throw CommandError(config + ": the design misses its [check] tolerances: " + join(failures, "; "));
}

// "6,12,24" (or one count) into participant counts, each at least 1.
std::vector<int> parse_counts(const std::string& text) {
  std::vector<int> out;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t end = std::min(text.find(',', start), text.size());
    const std::string item = text.substr(start, end - start);
    int v = 0;
    char rest = 0;
    if (std::sscanf(item.c_str(), "%d%c", &v, &rest) != 1 || v < 1 || v > 10000)
      throw CommandError("--participants " + text + ": '" + item + "' is not a count from 1 to 10000 (give 12, or 6,12,24)");
    out.push_back(v);
    start = end + 1;
  }
  return out;
}

// A grid of participant counts: per point the table, then power and precision against the
// counts (a PNG with --plot).
void grid(const StudyConfig& c, const Sources& sources, DesignCheckOptions o, const std::vector<int>& counts, bool as_json,
          const std::string& plot) {
  std::vector<DesignCheck> points;
  std::string json = "{\"grid\": [";
  for (int n : counts) {
    o.participants = n;
    points.push_back(check_design(c, sources, o));
    if (as_json) json += std::string(points.size() > 1 ? ", " : "") + design_check_json(points.back());
    else print_table(points.back()), std::printf("\n");
  }
  if (as_json) std::printf("%s]}\n", json.c_str());
  if (plot.empty()) return;
  analysis::Panel precision, power;
  precision.title = "Precision: SD of the group threshold between studies";
  precision.y_label = "SD (Table 2's units)";
  power.title = "Power: share of studies with p (thresholds) < 0.05";
  power.y_label = "power";
  for (analysis::Panel* p : {&precision, &power}) {
    p->x_label = "participants per study";
    p->y_from_zero = true;
  }
  for (std::size_t k = 0; k < c.conditions.size(); ++k) {
    analysis::Series s;
    s.label = c.conditions[k].id;
    s.colour = condition_colour(k);
    for (const DesignCheck& d : points) { s.x.push_back(d.participants); s.y.push_back(d.conditions[k].sd); }
    precision.series.push_back(s);
  }
  for (std::size_t j = 0; j < points.front().comparisons.size(); ++j) {
    analysis::Series s;
    s.label = points.front().comparisons[j].b + " / " + points.front().comparisons[j].a;
    s.colour = condition_colour(j);
    for (const DesignCheck& d : points) { s.x.push_back(d.participants); s.y.push_back(d.comparisons[j].power); }
    power.series.push_back(s);
  }
  std::vector<analysis::Panel> panels = {precision};
  if (!power.series.empty()) panels.push_back(power);
  drawing().write_plot(panels, plot, 900, 420, 1);
  std::printf("plot written to %s\n", plot.c_str());
}

// "K/N" into shard and shards.
void parse_shard(const std::string& text, DesignCheckOptions& o) {
  int k = -1, n = 0;
  char slash = 0, rest = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &k, &slash, &n, &rest) != 3 || slash != '/' || n < 1 || k < 0 || k >= n)
    throw CommandError("--shard " + text + ": give K/N with 0 <= K < N (say 0/4)");
  o.shard = k;
  o.shards = n;
}

void add_merge_command(CLI::App& check) {
  auto* cmd = check.add_subcommand("merge", "Put check-design --shard outputs together: the same table and JSON as one run");
  struct Args {
    std::vector<std::string> shards;
    bool json = false;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("SHARD", a->shards, "Each shard's JSON lines, every shard once")->required();
  cmd->add_flag("--json", a->json, "Print one JSON object");
  cmd->callback([a] {
    std::vector<std::filesystem::path> files(a->shards.begin(), a->shards.end());
    MergedShards m;
    try {
      m = merge_shards(files);
    } catch (const std::runtime_error& e) {
      throw CommandError(e.what());
    }
    finish(m.config.path.string(), summarise_studies(m.config, m.studies, m.options.participants), a->json);
  });
}

}  // namespace

void add_design_commands(CLI::App& app) {
  auto* cmd = app.add_subcommand("check-design", "Simulate whole studies of a config and check its thresholds against [check] tolerances");
  struct Args {
    std::string config, shard, participants = "12", plot;
    DesignCheckOptions options;
    long long seed = -1;
    bool json = false;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("CONFIG", a->config, "Study config (TOML)");
  cmd->add_option("--studies", a->options.studies, "Simulated studies")->capture_default_str()->check(CLI::Range(2, 100000));
  cmd->add_option("--participants", a->participants, "Participants per study; several (6,12,24) check each count, a grid")
      ->capture_default_str();
  cmd->add_option("--plot", a->plot, "With a grid: power and precision against the participant counts, as a PNG");
  cmd->add_option("--seed", a->seed, "Seed of the studies (default: the config's)")->check(seed_range());
  cmd->add_option("--bootstrap", a->options.bootstrap, "Bootstrap samples per group interval")->capture_default_str()->check(CLI::Range(20, 100000));
  cmd->add_option("--threads", a->options.threads, "Studies run side by side")->capture_default_str()->check(CLI::Range(1, 64));
  cmd->add_option("--shard", a->shard, "K/N: only the studies whose index is K mod N, as JSON lines on stdout for `check-design merge`");
  cmd->add_flag("--json", a->json, "Print one JSON object");
  add_merge_command(*cmd);
  cmd->callback([cmd, a] {
    if (!cmd->get_subcommands().empty()) return;  // merge
    if (a->config.empty()) throw CommandError("check-design: CONFIG is required (or `check-design merge SHARD...`)");
    StudyConfig c;
    try {
      c = load_config(a->config);
    } catch (const ConfigError& e) {
      throw CommandError(e.what());
    }
    DesignCheckOptions o = a->options;
    o.seed = a->seed >= 0 ? static_cast<std::uint64_t>(a->seed) : c.seed;
    if (!a->shard.empty()) parse_shard(a->shard, o);
    const std::vector<int> counts = parse_counts(a->participants);
    o.participants = counts.front();
    if (counts.size() > 1 && !a->shard.empty()) throw CommandError("--shard: one participant count per shard, not a grid");
    if (counts.size() == 1 && !a->plot.empty()) throw CommandError("--plot: a plot is of a grid (--participants 6,12,24)");
    const bool tty = ::isatty(STDERR_FILENO);
    o.on_study = [&](int done) {
      if (tty) std::fprintf(stderr, "\r%d studies", done);
    };
    if (counts.size() > 1) {
      grid(c, load_sources(c), o, counts, a->json, a->plot);
      if (tty) std::fprintf(stderr, "\n");
      return;
    }
    const std::vector<StudyResult> studies = simulate_studies(c, load_sources(c), o);
    if (tty) std::fprintf(stderr, "\n");
    if (!a->shard.empty()) {
      // A shard that cannot be written whole (a full disk under a redirect) exits 1; merge refuses
      // the part it may have left.
      if (std::fputs(shard_lines(c, o, studies).c_str(), stdout) < 0 || std::fflush(stdout) != 0)
        throw CommandError("check-design --shard: its lines cannot be written to stdout");
      return;
    }
    finish(a->config, summarise_studies(c, studies, o.participants), a->json);
  });
}

}  // namespace ballistic::experiment
