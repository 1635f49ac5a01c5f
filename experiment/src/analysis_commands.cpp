// fit and metric: psychometric fits of response data, and the ballistic error metric of a motion.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "ballistic/analysis/bootstrap.h"
#include "ballistic/analysis/data_tsv.h"
#include "ballistic/analysis/metric.h"
#include "ballistic/analysis/plot.h"
#include "ballistic/core/file_read.h"
#include "ballistic/experiment/commands.h"
#include "cli_checks.h"
#include "ballistic/stimulus/bvh.h"
#include "drawing.h"
#include "formatting.h"

namespace ballistic::experiment {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// A data or constants file, whole: a regular file of at most 64 MiB.
std::string read_text(const fs::path& path) {
  try {
    return core::read_regular_file(path, {std::size_t{64} << 20, "a data file"});
  } catch (const std::runtime_error& e) {
    throw CommandError(e.what());
  }
}

analysis::Data read_data(const fs::path& path) {
  try {
    return analysis::parse_data_tsv(read_text(path), path.string());
  } catch (const std::invalid_argument& e) {
    throw CommandError(e.what());
  }
}

struct FitArgs {
  std::string file, task, plot;
  std::string family{core::family_name(analysis::FitOptions{}.family)};
  double target = NAN, target_dprime = core::kPaperTargetDprime;
  analysis::BootstrapOptions bootstrap;
  bool json = false;
};

// The bootstrap options of a fit command: its samples and seed, and the target it asks for.
analysis::BootstrapOptions fit_bootstrap(const FitArgs& a) {
  analysis::BootstrapOptions b = a.bootstrap;
  b.target = analysis::Target::dprime(a.target_dprime);
  if (!std::isnan(a.target)) {
    if (!(a.target > 0 && a.target < 1)) throw CommandError("--target must be a probability in (0, 1)");
    b.target = analysis::Target::probability(a.target);
  }
  if (b.target.kind == analysis::Target::Kind::Dprime && !(b.target.value > 0)) throw CommandError("--target-dprime must be positive");
  return b;
}

json fit_json(const analysis::FitResult& r, const analysis::BootstrapOptions& b, const analysis::BootstrapResult& br) {
  return {{"family", core::family_name(r.family)},
          {"task", core::task_name(r.task)},
          {"alpha", r.params.alpha},
          {"beta", r.params.beta},
          {"lambda", r.params.lambda},
          {"gamma", r.params.gamma},
          {"se", {{"alpha", r.se.alpha}, {"beta", r.se.beta}, {"lambda", r.se.lambda}, {"gamma", r.se.gamma}}},
          {"target", {{"kind", b.target.kind == analysis::Target::Kind::Dprime ? "dprime" : "probability"}, {"value", b.target.value}}},
          {"threshold", br.threshold},
          {"threshold_ci", interval_or_null(br.threshold_ci)},
          {"alpha_ci", interval_or_null(br.alpha_ci)},
          {"beta_ci", interval_or_null(br.beta_ci)},
          {"loglik", r.loglik},
          {"deviance", r.deviance},
          {"deviance_p", br.deviance_p},
          {"bootstrap_samples", br.samples},
          {"bootstrap_used", br.used},
          {"converged", r.converged},
          {"message", r.message}};
}

void run_fit(const FitArgs& a) {
  const analysis::Data data = read_data(a.file);
  analysis::FitOptions o;
  o.task = core::parse_task(a.task);
  o.family = core::parse_family(a.family);
  const analysis::BootstrapOptions b = fit_bootstrap(a);
  const analysis::FitResult r = [&] {
    try { return analysis::fit(data, o); } catch (const std::invalid_argument& e) { throw CommandError(a.file + ": " + e.what()); }
  }();
  analysis::BootstrapResult br;
  try {
    br = analysis::bootstrap(data, o, r, b);
  } catch (const std::exception& e) {
    throw CommandError(a.file + ": no threshold: " + e.what());
  }
  if (!a.plot.empty()) drawing().write_plot({analysis::psychometric_panel(data, r, br.threshold, br.threshold_ci, "level")}, a.plot, 900, 520, 1);
  if (a.json) {
    std::printf("%s\n", fit_json(r, b, br).dump(2).c_str());
    return;
  }
  std::printf("%s fit (%s): alpha %.5g, beta %.5g, lambda %.3g, gamma %.3g; deviance %.3g (p %.3g)%s\n",
              std::string(core::family_name(r.family)).c_str(), a.task.c_str(), r.params.alpha, r.params.beta, r.params.lambda,
              r.params.gamma, r.deviance, br.deviance_p, r.converged ? "" : " NOT CONVERGED");
  std::printf("threshold %.5g, 95%% interval [%.5g, %.5g] (%d of %d bootstrap refits)\n", br.threshold, br.threshold_ci[0],
              br.threshold_ci[1], br.used, br.samples);
}

void add_fit_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("fit", "Fit a psychometric function to response data, with a bootstrap interval");
  auto a = std::make_shared<FitArgs>();
  cmd->add_option("DATA", a->file, "TSV with a header 'level k n' or 'level response'")->required();
  cmd->add_option("--task", a->task, "2afc or yesno")->required()->check(parses_as(core::parse_task));
  cmd->add_option("--family", a->family, core::family_names())->capture_default_str()
      ->check(parses_as(core::parse_family));
  auto* t = cmd->add_option("--target", a->target, "Threshold at this probability of a positive response");
  cmd->add_option("--target-dprime", a->target_dprime, "Threshold at this d' (the paper's by default)")->capture_default_str()->excludes(t);
  cmd->add_option("--bootstrap", a->bootstrap.samples, "Parametric bootstrap samples")->capture_default_str()->check(CLI::Range(10, 1000000));
  cmd->add_option("--seed", a->bootstrap.seed, "Seed")->capture_default_str();
  cmd->add_flag("--json", a->json, "Print one JSON object");
  cmd->add_option("--plot", a->plot, "Write the fit as a PNG")->check(non_empty());
  cmd->callback([a] { run_fit(*a); });
}

struct MetricArgs {
  std::string file, thresholds, plot, source;
  bool json = false;
};

json metric_json(const std::string& file, const analysis::MetricResult& r, const json& failing) {
  return {{"file", file},
          {"g_eff", r.g_eff},
          {"gravity_pass", r.gravity_pass},
          {"h_err_min", r.h_err_min},
          {"h_err_max", r.h_err_max},
          {"v_err_min", r.v_err_min},
          {"v_err_max", r.v_err_max},
          {"composite_max", r.composite_max},
          {"pass", r.pass},
          {"flight_start_frame", r.flight.start_frame},
          {"flight_end_frame", r.flight.end_frame},
          {"windows", r.windows.size()},
          {"failing_windows", failing}};
}

void run_metric(const MetricArgs& a) {
  analysis::MetricThresholds th = analysis::MetricThresholds::paper();
  if (!a.thresholds.empty()) {
    try { th = analysis::MetricThresholds::parse_tsv(read_text(a.thresholds), a.thresholds); }
    catch (const std::invalid_argument& e) { throw CommandError(e.what()); }
  }
  const auto evaluate = [&](const std::string& file) {
    const stimulus::Motion m = stimulus::read_bvh(file);
    try { return analysis::evaluate_metric(m, th); } catch (const std::exception& e) { throw CommandError(file + ": " + e.what()); }
  };
  const analysis::MetricResult r = evaluate(a.file);
  if (!a.plot.empty()) {
    const std::optional<analysis::MetricResult> s = a.source.empty() ? std::nullopt : std::optional(evaluate(a.source));
    drawing().write_plot(s ? analysis::velocity_panels(*s, &r) : analysis::velocity_panels(r, nullptr), a.plot, 900, 420, 1);
  }
  json failing = json::array();
  for (const auto& w : r.windows)
    if (w.fails) failing.push_back({{"start_s", w.start}, {"h_err", w.h_err}, {"v_err", w.v_err}, {"composite", w.composite}});
  if (a.json) {
    std::printf("%s\n", metric_json(a.file, r, failing).dump(2).c_str());
    return;
  }
  std::printf("%s: %s. g_eff %.2f m/s^2 (%s); horizontal %.3f..%.3f m/s, vertical %.3f..%.3f m/s, composite max %.2f; "
              "%zu of %zu windows fail\n",
              a.file.c_str(), r.pass ? "PASS" : "FAIL", r.g_eff, r.gravity_pass ? "ok" : "outside bounds", r.h_err_min, r.h_err_max,
              r.v_err_min, r.v_err_max, r.composite_max, failing.size(), r.windows.size());
}

void add_metric_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("metric", "Check a motion's flight against the ballistic error metric (paper section 5)");
  auto a = std::make_shared<MetricArgs>();
  cmd->add_option("FILE", a->file, "BVH file")->required();
  cmd->add_flag("--json", a->json, "Print one JSON object");
  cmd->add_option("--thresholds", a->thresholds, "TSV of metric constants (layout of metric_constants.tsv)");
  cmd->add_option("--plot", a->plot, "Write its centre-of-mass velocities as a PNG")->check(non_empty());
  cmd->add_option("--source", a->source, "With --plot: draw this unmodified motion's velocities too (Figure 6)");
  cmd->callback([a] { run_metric(*a); });
}

}  // namespace

void add_analysis_commands(CLI::App& app) {
  add_fit_command(app);
  add_metric_command(app);
}

}  // namespace ballistic::experiment
