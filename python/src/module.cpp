// The Python module `ballistic`: the library's staircases, QUEST+, simulated observers and
// fits, for labs that drive experiments from Python. Names and arguments follow the program's;
// errors raise ValueError or RuntimeError with the library's messages.
#include <algorithm>
#include <cmath>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "ballistic/analysis/bootstrap.h"
#include "ballistic/analysis/fit.h"
#include "ballistic/analysis/metric.h"
#include "ballistic/core/atomic_file.h"
#include "ballistic/core/random.h"
#include "ballistic/experiment/config.h"
#include "ballistic/experiment/design_check.h"
#include "ballistic/experiment/session.h"
#include "ballistic/staircase/observer.h"
#include "ballistic/staircase/quest_plus.h"
#include "ballistic/staircase/staircase.h"
#include "ballistic/stimulus/bvh.h"
#include "ballistic/stimulus/flight.h"
#include "ballistic/stimulus/kinematics.h"
#include "ballistic/stimulus/perturb.h"
#include "ballistic/stimulus/source_jump.h"
#include "ballistic/stimulus/synthetic.h"

namespace py = pybind11;
using namespace ballistic;

namespace {

staircase::Staircase make_staircase(const std::string& rule, double start, const std::vector<double>& steps,
                                    const std::vector<double>& up_steps, const std::vector<double>& down_steps,
                                    const std::string& step_type, std::optional<double> min, std::optional<double> max,
                                    std::optional<int> trials, std::optional<int> reversals, int discard, int last,
                                    bool initial_one_up_one_down) {
  staircase::StaircaseConfig c;
  c.rule = staircase::parse_rule(rule);
  c.start = start;
  if (!steps.empty()) c.steps = steps;
  c.up_steps = up_steps;
  c.down_steps = down_steps;
  c.step_type = staircase::parse_step_type(step_type);
  if (min) c.min_level = *min;
  if (max) c.max_level = *max;
  c.max_trials = trials.value_or(0);
  c.max_reversals = reversals.value_or(0);
  c.termination = staircase::termination_for(c.max_reversals, c.max_trials);
  c.discard_reversals = discard;
  c.estimate_reversals = last;
  c.initial_one_up_one_down = initial_one_up_one_down;
  return staircase::Staircase(c);
}

py::dict estimate_dict(const staircase::Estimate& e) {
  py::dict d;
  d["mean"] = e.mean;
  d["sd"] = e.sd;
  d["reversals_used"] = e.count;
  return d;
}

struct Fit {
  analysis::FitResult result;
  analysis::Data data;
  analysis::FitOptions options;
  std::optional<analysis::BootstrapResult> bootstrap;
  analysis::BootstrapOptions bootstrap_options;  // as the bootstrap ran

  static analysis::Target target(std::optional<double> p, std::optional<double> dprime, const char* who) {
    if (p && dprime) throw std::invalid_argument(std::string(who) + ": give p or dprime, not both");
    return p ? analysis::Target::probability(*p) : analysis::Target::dprime(dprime.value_or(core::kPaperTargetDprime));
  }
  double threshold(std::optional<double> p, std::optional<double> dprime) const {
    return analysis::threshold(result, target(p, dprime, "threshold"));
  }
  // The bootstrap's interval at the asked target (neither: the fit's own): the same samples
  // (same seed) refitted and read there.
  py::object threshold_ci(std::optional<double> p, std::optional<double> dprime) const {
    if (!bootstrap) return py::none();
    analysis::BootstrapOptions b = bootstrap_options;
    if (p || dprime) b.target = target(p, dprime, "threshold_ci");
    if (b.target.kind == bootstrap_options.target.kind && b.target.value == bootstrap_options.target.value)
      return py::make_tuple(bootstrap->threshold_ci[0], bootstrap->threshold_ci[1]);  // the bootstrap's own: no new one
    const analysis::BootstrapResult r = analysis::bootstrap(data, options, result, b);
    return py::make_tuple(r.threshold_ci[0], r.threshold_ci[1]);
  }
};

Fit fit(const std::vector<double>& levels, const std::vector<double>& k, const std::vector<double>& n, const std::string& task,
        const std::string& family, int bootstrap, std::uint64_t seed, std::optional<double> p, std::optional<double> dprime) {
  Fit f;
  f.data = analysis::Data::grouped(levels, k, n);
  f.options.task = core::parse_task(task);
  f.options.family = core::parse_family(family);
  f.result = analysis::fit(f.data, f.options);
  if (bootstrap > 0) {
    analysis::BootstrapOptions b;
    b.samples = bootstrap;
    b.seed = seed;
    b.target = Fit::target(p, dprime, "fit");
    f.bootstrap = analysis::bootstrap(f.data, f.options, f.result, b);
    f.bootstrap_options = b;
  }
  return f;
}

staircase::QuestPlus make_quest(const std::vector<double>& stimuli, const std::vector<double>& thresholds, const std::vector<double>& slopes,
                                const std::vector<double>& lapses, const std::vector<double>& guess, const std::string& family,
                                const std::string& scale, const std::string& selection, double target, int trials, double stop_sd,
                                std::uint64_t seed) {
  staircase::QuestPlusConfig c;
  c.family = staircase::parse_quest_family(family);
  c.scale = staircase::parse_weibull_scale(scale);
  c.stimuli = stimuli;
  c.threshold.values = thresholds;
  c.slope.values = slopes;
  c.guess.values = guess;
  c.lapse.values = lapses;
  c.selection = staircase::parse_quest_selection(selection);
  if (c.family == core::Family::SignalDetectionLinear) c.target_dprime = target;
  else c.target_probability = target;
  c.max_trials = trials;
  c.stop_sd = stop_sd;
  if (trials == 0 && stop_sd == 0) c.max_trials = 1 << 30;  // Python drives the loop itself
  c.seed = seed;
  return staircase::QuestPlus(c);
}

py::dict quest_estimate(const staircase::QuestPlus& q) {
  const staircase::QuestEstimate e = q.estimate();
  const auto names = staircase::quest_parameter_names(q.config().family);
  py::dict d, sd, mode;
  for (int a = 0; a < 4; ++a) {
    d[py::str(std::string(names[a]))] = e.parameters[a].mean;
    sd[py::str(std::string(names[a]))] = e.parameters[a].sd;
    mode[py::str(std::string(names[a]))] = e.parameters[a].mode;
  }
  d["level"] = e.level.mean;
  sd["level"] = e.level.sd;
  mode["level"] = e.level.mode;
  d["sd"] = sd;
  d["mode"] = mode;
  return d;
}

// The root joint's world position at every frame, metres: an N x 3 array.
py::array_t<double> root_positions(const stimulus::Motion& m) {
  const std::vector<glm::dvec3> all = stimulus::joint_positions(m);
  const std::size_t joints = m.skeleton.joints.size();
  py::array_t<double> out({static_cast<py::ssize_t>(m.frames), py::ssize_t{3}});
  auto a = out.mutable_unchecked<2>();
  for (int f = 0; f < m.frames; ++f)
    for (int k = 0; k < 3; ++k) a(f, k) = all[static_cast<std::size_t>(f) * joints][k];
  return out;
}

stimulus::Motion perturb(const stimulus::Motion& m, const std::string& error, double magnitude, std::optional<double> vertical,
                         const std::string& deseam) {
  using stimulus::ErrorSpec;
  const stimulus::ErrorVariety v = stimulus::parse_variety(error);
  const bool two_parts = stimulus::traits(v).two_parts();
  if (v == stimulus::ErrorVariety::None) throw std::invalid_argument("error: give " + stimulus::variety_names());
  if (!two_parts && vertical) throw std::invalid_argument("vertical goes only with a two-part error (error='composite')");
  if (two_parts && !vertical) throw std::invalid_argument("error='" + error + "' needs vertical=E2 (m/s)");
  ErrorSpec spec = stimulus::make_error(v, magnitude, vertical.value_or(0.0));
  spec.deseam = stimulus::parse_deseam(deseam);
  stimulus::validate(spec);
  return stimulus::apply_error(stimulus::prepare_source(m), spec);
}

// As `ballistic metric --json`, less the file and the failing windows' list.
py::dict metric(const stimulus::Motion& m) {
  const analysis::MetricResult r = analysis::evaluate_metric(m);
  py::dict d;
  d["g_eff"] = r.g_eff;
  d["gravity_pass"] = r.gravity_pass;
  d["h_err_min"] = r.h_err_min;
  d["h_err_max"] = r.h_err_max;
  d["v_err_min"] = r.v_err_min;
  d["v_err_max"] = r.v_err_max;
  d["composite_max"] = r.composite_max;
  d["pass"] = r.pass;
  d["flight_start_frame"] = r.flight.start_frame;
  d["flight_end_frame"] = r.flight.end_frame;
  d["windows"] = r.windows.size();
  int failing = 0;
  for (const auto& w : r.windows) failing += w.fails;
  d["failing_windows"] = failing;
  return d;
}

// Staircase, its defaults those of staircase::StaircaseConfig.
void bind_staircase(py::module_& m) {
  const staircase::StaircaseConfig d;
  py::class_<staircase::Staircase>(m, "Staircase",
                                   "A Levitt (1971) transformed up-down staircase. 'Positive' is the response that makes\n"
                                   "the task harder: correct in 2AFC, 'error seen' in yes/no.")
      .def(py::init(&make_staircase), py::arg("rule") = staircase::rule_name(d.rule), py::arg("start") = d.start,
           py::arg("steps") = std::vector<double>{}, py::arg("up_steps") = d.up_steps, py::arg("down_steps") = d.down_steps,
           py::arg("step_type") = std::string(staircase::step_type_name(d.step_type)), py::arg("min") = py::none(),
           py::arg("max") = py::none(), py::arg("trials") = py::none(), py::arg("reversals") = d.max_reversals,
           py::arg("discard") = d.discard_reversals, py::arg("last") = d.estimate_reversals,
           py::arg("initial_1up1down") = d.initial_one_up_one_down,
           "rule: 'N-down-M-up' or 'M-up-N-down'; start: first level; steps: sizes by reversals so far (the last\n"
           "repeats; default 0.1); up_steps/down_steps: weighted steps replacing steps in that direction;\n"
           "step_type: 'lin', 'log' (level * 10^step) or 'db'; min/max: bounds; trials/reversals: stop after\n"
           "either (None: no limit); discard/last: the estimate skips the first `discard` reversals and\n"
           "averages the last `last` of the rest (0: all).")
      .def_property_readonly("level", &staircase::Staircase::level, "The level to present next.")
      .def("update", &staircase::Staircase::update, py::arg("positive"), "Records the response at .level and moves.")
      .def_property_readonly("finished", &staircase::Staircase::finished, "True once the stopping rule holds.")
      .def_property_readonly("trials", &staircase::Staircase::trials, "Responses so far.")
      .def_property_readonly("reversals", &staircase::Staircase::reversals, "Reversals so far.")
      .def_property_readonly("reversal_levels", &staircase::Staircase::reversal_levels, "The levels at each reversal.")
      .def_property_readonly("target_probability", py::overload_cast<>(&staircase::Staircase::target_probability, py::const_),
                             "P(positive) the rule and its final steps converge on.")
      .def("estimate", [](const staircase::Staircase& s) { return estimate_dict(s.estimate()); },
           "The mean and SD of the reversal levels used: {'mean', 'sd', 'reversals_used'} (mean NaN while none).")
      .def("to_json", &staircase::Staircase::to_json, "The whole state as JSON.")
      .def_static("from_json", &staircase::Staircase::from_json, py::arg("json"), "A staircase from to_json()'s text.");
}

// Random streams and simulated observers.
void bind_observers(py::module_& m) {
  py::class_<std::mt19937_64>(m, "Random",
                              "A random stream as the C++ simulations draw from: Random(seed, run) is run `run` of\n"
                              "`ballistic staircase-sim --seed seed` (and staircase::simulate), so a Python loop that\n"
                              "answers with Observer.respond(level, stream) meets the same responses.")
      .def(py::init([](std::uint64_t seed, std::uint64_t run) { return std::mt19937_64(core::derive_seed(seed, {run})); }),
           py::arg("seed"), py::arg("run") = 0);

  py::class_<staircase::Observer>(m, "Observer", "A simulated observer, from the program's observer specs.")
      .def(py::init(&staircase::parse_observer), py::arg("spec"),
           "spec: e.g. 'cumnorm:alpha=0.5,beta=0.2,gamma=0.5,lambda=0.02', 'weibull:alpha=0.3,beta=3,gamma=0.5',\n"
           "'sdt2afc:alpha=0.1,beta=1', 'sdtyn:alpha=0.1,beta=1,c=1' or 'paper:condition=H_accel'.")
      .def("probability", &staircase::Observer::probability, py::arg("level"), "P(positive response) at level.")
      .def(
          "respond",
          [](const staircase::Observer& o, double level, std::uint64_t rng_seed) {
            std::mt19937_64 rng(core::mix_seed(rng_seed));
            return o.respond(level, rng).positive;
          },
          py::arg("level"), py::arg("rng_seed"), "One response (True: positive) drawn from a generator seeded by rng_seed.")
      .def(
          "respond",
          [](const staircase::Observer& o, double level, std::mt19937_64& stream) { return o.respond(level, stream).positive; },
          py::arg("level"), py::arg("stream"), "The next response (True: positive) drawn from a Random stream.");
}

// Fit and fit().
void bind_fits(py::module_& m) {
  py::class_<Fit>(m, "Fit", "A maximum-likelihood psychometric fit (see ballistic.fit).")
      .def_property_readonly("alpha", [](const Fit& f) { return f.result.params.alpha; })
      .def_property_readonly("beta", [](const Fit& f) { return f.result.params.beta; })
      .def_property_readonly("lambda_", [](const Fit& f) { return f.result.params.lambda; }, "The lapse rate.")
      .def_property_readonly("gamma", [](const Fit& f) { return f.result.params.gamma; }, "The guess (false-alarm) rate.")
      .def_property_readonly("deviance", [](const Fit& f) { return f.result.deviance; })
      .def_property_readonly("loglik", [](const Fit& f) { return f.result.loglik; })
      .def_property_readonly("converged", [](const Fit& f) { return f.result.converged; })
      .def("threshold", &Fit::threshold, py::arg("p") = py::none(), py::arg("dprime") = py::none(),
           "The level where P(positive) = p, or where d' = dprime (default: the paper's 0.25).")
      .def("threshold_ci", &Fit::threshold_ci, py::arg("p") = py::none(), py::arg("dprime") = py::none(),
           "The bootstrap's 95 % interval of the threshold at probability p or d' = dprime, as threshold() reads it\n"
           "(neither: at fit()'s own target); None without a bootstrap.");

  static const std::string fit_doc = "Fits a psychometric function to k positive responses of n at each level.\n"
                                     "task: '2afc' or 'yesno'; family: " + core::family_names() + "; bootstrap: parametric\n"
                                     "bootstrap samples for threshold_ci, at probability p or d' = dprime (default 0.25). As `ballistic fit`.";
  m.def("fit", &fit, py::arg("levels"), py::arg("k"), py::arg("n"), py::arg("task") = "2afc", py::arg("family") = "cumnorm",
        py::arg("bootstrap") = 0, py::arg("seed") = 0, py::arg("p") = py::none(), py::arg("dprime") = py::none(), fit_doc.c_str());
}

// QuestPlus, its defaults those of staircase::QuestPlusConfig.
void bind_quest(py::module_& m) {
  const staircase::QuestPlusConfig d;
  py::class_<staircase::QuestPlus>(m, "QuestPlus",
                                   "QUEST+ (Watson 2017): each trial presents the stimulus that minimises the expected\n"
                                   "entropy of the posterior over every parameter.")
      .def(py::init(&make_quest), py::arg("stimuli"), py::arg("thresholds"), py::arg("slopes"), py::arg("lapses"),
           py::arg("guess") = d.guess.values, py::arg("family") = std::string(core::family_name(d.family)),
           py::arg("scale") = std::string(staircase::weibull_scale_name(d.scale)),
           py::arg("selection") = std::string(staircase::quest_selection_name(d.selection)), py::arg("target") = d.target_probability,
           py::arg("trials") = d.max_trials, py::arg("stop_sd") = d.stop_sd, py::arg("seed") = d.seed,
           "stimuli, thresholds, slopes, lapses, guess: the grids (guess: one rate or a grid; for family\n"
           "'sdt-linear' ('sdt-line'), thresholds are the intercepts and guess the criteria); family: a sigmoid\n"
           "family or 'sdt-linear'; scale: the Weibull's 'linear', 'log10' or 'dB' (as the questplus package);\n"
           "selection: 'min-entropy', 'min-n-entropy' or 'min-variance'; target: the probability (or, sdt-linear,\n"
           "the d') whose level estimate() reports; trials/stop_sd: when .finished (0: never).")
      .def_property_readonly("next_stimulus", &staircase::QuestPlus::level, "The stimulus to present next.")
      .def(
          "update",
          [](staircase::QuestPlus& q, double stimulus, bool correct) {
            if (stimulus == q.level()) q.update(correct);
            else q.observe(stimulus, correct);
          },
          py::arg("stimulus"), py::arg("correct"),
          "Takes the response at `stimulus` into the posterior and chooses the next stimulus (a stimulus other\n"
          "than next_stimulus is taken in too, but does not count as one of its trials).")
      .def_property_readonly("finished", &staircase::QuestPlus::finished)
      .def_property_readonly("trials", &staircase::QuestPlus::trials)
      .def_property_readonly("entropy", &staircase::QuestPlus::entropy, "The posterior's entropy, nats.")
      .def_property_readonly("posterior", &staircase::QuestPlus::posterior,
                             "The posterior over the grid, flat, axes (threshold, slope, guess, lapse), lapse fastest.")
      .def("estimate", &quest_estimate,
           "Posterior means by parameter name ('threshold', 'slope', 'guess', 'lapse'; or 'intercept', 'slope',\n"
           "'criterion', 'lapse'), 'level' (the target's level), and 'sd' and 'mode' dicts of the same.")
      .def("to_json", &staircase::QuestPlus::to_json, "The whole state (config and history) as JSON.")
      .def_static("from_json", &staircase::QuestPlus::from_json, py::arg("json"), "A QuestPlus from to_json()'s text.");
}

// Motion, BVH files, the built-in jumps, perturb() and metric().
void bind_motions(py::module_& m) {
  py::class_<stimulus::Motion>(m, "Motion", "A motion-captured (or synthetic) clip: a skeleton and its frames.")
      .def_readonly("frame_time", &stimulus::Motion::frame_time, "Seconds between frames.")
      .def_readonly("frames", &stimulus::Motion::frames)
      .def_property_readonly("root_positions", &root_positions, "The root joint's world position per frame: N x 3, metres, Y up.")
      .def(
          "flight",
          [](const stimulus::Motion& mo) {
            const stimulus::FlightPhase f = stimulus::detect_flights(mo).main();
            return py::make_tuple(f.start_frame, f.end_frame);
          },
          "(start, end) frames of the longest flight phase: the lowest joint more than 7 cm above the ground.")
      .def(
          "save_bvh", [](const stimulus::Motion& mo, const std::filesystem::path& path) { core::write_file_atomically(path, stimulus::format_bvh(mo)); },
          py::arg("path"), "Writes the motion as BVH (atomically: a complete file or none).");
  m.def("load_bvh", [](const std::filesystem::path& path) { return stimulus::read_bvh(path); }, py::arg("path"),
        "Reads a BVH file (lengths to metres, CMU's scale by default); errors name the file and line.");
  m.def("synthetic_jump", &stimulus::builtin_jump, py::arg("i"), "Built-in synthetic jump i (1-7), as `ballistic synth` writes them.");
  m.def("perturb", &perturb, py::arg("motion"), py::arg("error") = "vertical", py::arg("magnitude") = 0.2, py::arg("vertical") = py::none(),
        py::arg("deseam") = "paper",
        "The motion with a physics error in its flight phase, by the paper's appendix routines, as `ballistic perturb`:\n"
        "error 'horizontal', 'vertical' or 'lateral' (magnitude in m/s; + along the jump, up, or to its left),\n"
        "'gravity' (magnitude: the new constant,\n"
        "m/s^2, e.g. -12) or 'composite' (magnitude horizontal, `vertical` vertical, m/s). deseam 'paper' closes a\n"
        "vertical or gravity error's landing seam inside the flight (the appendix), 'after-landing' just after it.");
  m.def("metric", &metric, py::arg("motion"),
        "The ballistic error metric (paper section 5) of the motion's flight: a dict as `ballistic metric --json`\n"
        "(failing_windows as a count).");
}

}  // namespace

// check-design's work in pieces, for joblib or Dask: one study's result (what a shard writes)
// and the check's figures from many.
void bind_design(py::module_& m) {
  const py::object loads = py::module_::import("json").attr("loads");
  m.def(
      "simulate_study",
      [loads](const std::filesystem::path& config_path, std::optional<std::uint64_t> seed, int participants, int index, int bootstrap) {
        const experiment::StudyConfig c = experiment::load_config(config_path);
        experiment::DesignCheckOptions o;
        o.seed = seed.value_or(c.seed);
        o.participants = participants;
        o.bootstrap = bootstrap;
        std::string line;
        {
          py::gil_scoped_release unlocked;
          line = experiment::study_result_json(experiment::simulate_study(c, experiment::load_sources(c), o, index));
        }
        return loads(line);
      },
      py::arg("config_path"), py::arg("seed") = py::none(), py::arg("participants") = 12, py::arg("index") = 0, py::arg("bootstrap") = 200,
      "Study `index` of `ballistic check-design CONFIG --seed SEED` (default: the config's seed), simulated and reported:\n"
      "a dict of each condition's group threshold and interval and each comparison's ratio and p (a shard's line).");
  m.def(
      "summarise_studies",
      [loads](const std::filesystem::path& config_path, const py::list& studies, int participants) {
        const experiment::StudyConfig c = experiment::load_config(config_path);
        const py::object dumps = py::module_::import("json").attr("dumps");
        std::vector<experiment::StudyResult> results;
        for (const py::handle& s : studies) results.push_back(experiment::parse_study_result(py::str(dumps(s))));
        std::sort(results.begin(), results.end(), [](const auto& a, const auto& b) { return a.index < b.index; });
        return loads(experiment::design_check_json(experiment::summarise_studies(c, results, participants)));
      },
      py::arg("config_path"), py::arg("studies"), py::arg("participants") = 12,
      "check-design's figures (its --json, as a dict) from simulate_study's results, in any order.");
}

PYBIND11_MODULE(ballistic, m) {
  m.doc() =
      "ballistic: adaptive perception experiments on errors in animated human motion (Reitsma & Pollard 2003).\n\n"
      "Levitt staircases, QUEST+, simulated observers and psychometric fits from the C++ library.\n"
      "Levels are in the paper's units: m/s for velocity errors, m/s^2 for gravity errors.";
  bind_staircase(m);
  bind_observers(m);
  bind_fits(m);
  bind_quest(m);
  bind_motions(m);
  bind_design(m);
  m.attr("__version__") = BALLISTIC_VERSION;
}
