#include "ballistic/experiment/config.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include <toml++/toml.h>

#include "ballistic/core/constants.h"
#include "ballistic/core/names.h"
#include "ballistic/experiment/participant_texts.h"
#include "ballistic/logging/log.h"
#include "ballistic/staircase/observer.h"

namespace ballistic::experiment {
namespace {

struct Reader {
  std::string file;

  [[noreturn]] void fail(const toml::node& n, const std::string& key, const std::string& why) const {
    throw ConfigError(file + ":" + std::to_string(n.source().begin.line) + ": " + key + ": " + why);
  }
  [[noreturn]] void fail_line(int line, const std::string& key, const std::string& why) const {
    throw ConfigError(file + ":" + std::to_string(line) + ": " + key + ": " + why);
  }

  void only(const toml::table& t, const std::string& where, std::initializer_list<const char*> keys) const {
    const std::set<std::string> allowed(keys.begin(), keys.end());
    for (const auto& [k, v] : t)
      if (!allowed.count(std::string(k.str())))
        fail(v, where.empty() ? std::string(k.str()) : where + "." + std::string(k.str()), "unknown key");
  }

  const toml::table* table(const toml::table& t, const char* key, const std::string& where) const {
    const toml::node* n = t.get(key);
    if (!n) return nullptr;
    if (!n->is_table()) fail(*n, where + key, "must be a table");
    return n->as_table();
  }

  double number(const toml::table& t, const char* key, const std::string& where, double fallback, double lo, double hi,
                bool required = false) const {
    const toml::node* n = t.get(key);
    if (!n) {
      if (required) fail_line(t.source().begin.line, where + key, "missing");
      return fallback;
    }
    double v;
    if (auto i = n->value_exact<int64_t>()) v = static_cast<double>(*i);
    else if (auto d = n->value_exact<double>()) v = *d;
    else fail(*n, where + key, "must be a number");
    if (!std::isfinite(v) || v < lo || v > hi)
      fail(*n, where + key, "must lie in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return v;
  }

  int integer(const toml::table& t, const char* key, const std::string& where, int fallback, int lo, int hi) const {
    const toml::node* n = t.get(key);
    if (!n) return fallback;
    auto i = n->value_exact<int64_t>();
    if (!i) fail(*n, where + key, "must be a whole number");
    if (*i < lo || *i > hi) fail(*n, where + key, "must lie in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return static_cast<int>(*i);
  }

  // A whole number from a short list.
  int one_of(const toml::table& t, const char* key, const std::string& where, int fallback, std::initializer_list<int> allowed) const {
    const int v = integer(t, key, where, fallback, std::min(allowed), std::max(allowed));
    if (std::find(allowed.begin(), allowed.end(), v) != allowed.end()) return v;
    std::string list;
    for (int a : allowed) list += (list.empty() ? "" : ", ") + std::to_string(a);
    fail(*t.get(key), where + key, "must be one of " + list);
  }

  bool boolean(const toml::table& t, const char* key, const std::string& where, bool fallback) const {
    const toml::node* n = t.get(key);
    if (!n) return fallback;
    auto b = n->value_exact<bool>();
    if (!b) fail(*n, where + key, "must be true or false");
    return *b;
  }

  std::string string(const toml::table& t, const char* key, const std::string& where, const std::string& fallback,
                     std::initializer_list<const char*> choices = {}, bool required = false) const {
    const toml::node* n = t.get(key);
    if (!n) {
      if (required) fail_line(t.source().begin.line, where + key, "missing");
      return fallback;
    }
    auto s = n->value_exact<std::string>();
    if (!s) fail(*n, where + key, "must be a string");
    if (choices.size()) {
      bool ok = false;
      std::string list;
      for (const char* c : choices) { ok = ok || *s == c; list += (list.empty() ? "" : ", ") + std::string(c); }
      if (!ok) fail(*n, where + key, "'" + *s + "' is not one of " + list);
    }
    return *s;
  }

  std::vector<double> numbers(const toml::table& t, const char* key, const std::string& where) const {
    std::vector<double> out;
    const toml::node* n = t.get(key);
    if (!n) return out;
    if (auto d = n->value_exact<double>()) return {*d};
    if (auto i = n->value_exact<int64_t>()) return {static_cast<double>(*i)};
    const toml::array* a = n->as_array();
    if (!a) fail(*n, where + key, "must be a number or a list of numbers");
    for (const toml::node& e : *a) {
      if (auto d = e.value_exact<double>()) out.push_back(*d);
      else if (auto i = e.value_exact<int64_t>()) out.push_back(static_cast<double>(*i));
      else fail(e, where + key, "must hold numbers only");
      if (!std::isfinite(out.back())) fail(e, where + key, "must hold finite numbers");
    }
    return out;
  }
};

}  // namespace

namespace {
// `composite = { horizontal = H, vertical = V }`: a composite condition's parts per unit level.
void read_composite(const Reader& r, const toml::table& t, Condition& k) {
  const toml::table* w = r.table(t, "composite", "condition.");
  if (!w) return;
  if (!stimulus::traits(k.variety).two_parts()) r.fail(*t.get("composite"), "condition.composite", "only for a two-part error (composite)");
  r.only(*w, "condition.composite", {"horizontal", "vertical"});
  k.composite_horizontal = r.number(*w, "horizontal", "condition.composite.", k.composite_horizontal, -10.0, 10.0);
  k.composite_vertical = r.number(*w, "vertical", "condition.composite.", k.composite_vertical, -10.0, 10.0);
  if (k.composite_horizontal == 0 && k.composite_vertical == 0)
    r.fail(*t.get("composite"), "condition.composite", "horizontal and vertical cannot both be 0");
}
}  // namespace

stimulus::ErrorSpec Condition::error_at(double level) const {
  if (!stimulus::traits(variety).two_parts()) return stimulus::make_error(variety, signed_value(level));
  return stimulus::make_error(variety, sign * level * composite_horizontal, sign * level * composite_vertical);
}

double Condition::training_level() const {
  if (quest) return quest->stimuli.back();
  return fixed_levels.empty() ? staircase.start : fixed_levels.back();
}

double Condition::signed_value(double level) const { return stimulus::zero_value(variety) + sign * level; }

std::optional<core::PaperCondition> Condition::paper_condition() const { return stimulus::traits(variety).paper[sign > 0 ? 0 : 1]; }

namespace {

// An observer of the config: "paper", "metric" (study-wide only) or a staircase-sim spec, checked.
SimulatedObserver read_observer(const Reader& r, const toml::table& t, const std::string& where, bool study_wide) {
  const std::string spec = r.string(t, "observer", where, "paper");
  if (spec == "paper") return {ObserverKind::Paper, ""};
  if (spec == "metric") {
    if (!study_wide)
      r.fail(*t.get("observer"), where + "observer", "the metric observer judges every condition alike: set it in [simulation]");
    return {ObserverKind::Metric, ""};
  }
  try {
    staircase::parse_observer(spec);
  } catch (const std::invalid_argument& e) {
    r.fail(*t.get("observer"), where + "observer", std::string(e.what()) + (study_wide ? " (or paper, metric)" : " (or paper)"));
  }
  return {ObserverKind::Spec, spec};
}

void read_study(const Reader& r, const toml::table& root, StudyConfig& c) {
  const toml::table* study = r.table(root, "study", "");
  if (!study) r.fail_line(1, "study", "missing: give [study] with a name and a seed");
  r.only(*study, "study", {"name", "seed", "max_trials"});
  c.name = r.string(*study, "name", "study.", "", {}, true);
  if (!logging::valid_participant_id(c.name)) r.fail(*study->get("name"), "study.name", "letters, digits, '-' and '_' only");
  c.seed = static_cast<std::uint64_t>(r.number(*study, "seed", "study.", static_cast<double>(c.seed), 0, 9e15));
  c.max_trials = r.integer(*study, "max_trials", "study.", c.max_trials, 1, 100000);
}

void read_task(const Reader& r, const toml::table& root, StudyConfig& c) {
  const toml::table* t = r.table(root, "task", "");
  if (!t) return;
  if (const toml::node* old = t->get("rating"))
    r.fail(*old, "task.rating", "replaced by response = \"rating\" (the paper's one 0-9 scale) or \"yesno+confidence\" (E/N, then how sure)");
  r.only(*t, "task", {"kind", "response", "min_rt", "reject_fast", "catch_proportion", "intervals"});
  c.task = core::parse_task(r.string(*t, "kind", "task.", std::string(core::task_name(c.task)), {"yesno", "2afc"}));
  if (c.task == core::Task::TwoInterval) {
    c.response = ResponseScheme::TwoInterval;
    r.string(*t, "response", "task.", "2afc", {"2afc"});
  } else {
    const std::string scheme = r.string(*t, "response", "task.", "yesno", {"yesno", "rating", "yesno+confidence"});
    c.response = scheme == "rating" ? ResponseScheme::Rating : scheme == "yesno+confidence" ? ResponseScheme::YesNoConfidence : ResponseScheme::YesNo;
  }
  c.min_rt = r.number(*t, "min_rt", "task.", c.min_rt, 0.0, 10.0);
  c.reject_fast = r.boolean(*t, "reject_fast", "task.", c.reject_fast);
  c.catch_proportion = r.number(*t, "catch_proportion", "task.", c.task == core::Task::YesNo ? c.catch_proportion : 0.0, 0.0, 0.9);
  if (c.task == core::Task::TwoInterval && c.catch_proportion > 0) r.fail(*t, "task.catch_proportion", "two-interval tasks have no catch trials");
  if (c.task == core::Task::YesNo && c.catch_proportion <= 0) r.fail(*t, "task.catch_proportion", "yes/no needs catch trials for the false-alarm rate");
  const std::string intervals = r.string(*t, "intervals", "task.", "same-source", {"same-source", "different-sources"});
  c.different_sources = intervals == "different-sources";
  if (c.different_sources && c.task != core::Task::TwoInterval)
    r.fail(*t->get("intervals"), "task.intervals", "\"different-sources\" is for two-interval tasks (kind = \"2afc\")");
}

void read_motions(const Reader& r, const toml::table& root, const std::filesystem::path& path, StudyConfig& c) {
  if (const toml::table* t = r.table(root, "motions", "")) {
    r.only(*t, "motions", {"builtin", "files", "deseam", "gravity_levels"});
    c.deseam = stimulus::parse_deseam(r.string(*t, "deseam", "motions.", std::string(stimulus::deseam_name(c.deseam)),
                                               {"paper", "after-landing"}));
    c.gravity_from_source = r.string(*t, "gravity_levels", "motions.", "constant", {"constant", "from-source"}) == "from-source";
    for (double v : r.numbers(*t, "builtin", "motions.")) {
      if (v != std::floor(v) || v < 1 || v > 7) r.fail(*t->get("builtin"), "motions.builtin", "built-in jumps are numbered 1 to 7");
      c.builtin_motions.push_back(static_cast<int>(v));
    }
    if (const toml::node* f = t->get("files")) {
      const toml::array* a = f->as_array();
      if (!a) r.fail(*f, "motions.files", "must be a list of paths");
      for (const toml::node& e : *a) {
        auto s = e.value_exact<std::string>();
        if (!s) r.fail(e, "motions.files", "must hold strings");
        std::filesystem::path p(*s);
        if (p.is_relative()) p = path.parent_path() / p;
        c.motion_files.push_back(p);
      }
    }
  }
  if (c.builtin_motions.empty() && c.motion_files.empty()) c.builtin_motions = {1, 2, 3, 4, 5, 6, 7};
  if (c.different_sources && c.builtin_motions.size() + c.motion_files.size() < 2)
    r.fail(*root.get("motions"), "task.intervals", "\"different-sources\" needs at least two source jumps in [motions]");
}

// A level of condition k must make a spec the stimulus generator takes (stimulus::validate).
void check_level(const Reader& r, const toml::node& n, const std::string& key, const Condition& k, double level) {
  try {
    stimulus::validate(k.error_at(level));
  } catch (const std::invalid_argument& e) {
    char value[32];
    std::snprintf(value, sizeof value, "%g", level);
    r.fail(n, key, std::string("level ") + value + " " + k.unit() + " is not a sane error: " + e.what());
  }
}

void read_staircase(const Reader& r, const toml::table& s, Condition& k) {
  const std::string sw = "condition.staircase.";
  r.only(s, "condition.staircase", {"rule", "start", "low_start", "steps", "up_steps", "down_steps", "step_type", "min", "max",
                                    "reversals", "trials", "discard", "last", "initial_1up1down"});
  staircase::StaircaseConfig& sc = k.staircase;
  try {
    sc.rule = staircase::parse_rule(r.string(s, "rule", sw, staircase::rule_name(sc.rule)));
  } catch (const std::invalid_argument& e) {
    r.fail(*s.get("rule"), "condition.staircase.rule", e.what());
  }
  sc.start = r.number(s, "start", sw, 0, 0, 1000, true);
  if (s.get("low_start")) { k.two_staircases = true; k.low_start = r.number(s, "low_start", sw, 0, 0, 1000); }
  if (const auto steps = r.numbers(s, "steps", sw); !steps.empty()) sc.steps = steps;
  sc.up_steps = r.numbers(s, "up_steps", sw);
  sc.down_steps = r.numbers(s, "down_steps", sw);
  sc.step_type = staircase::parse_step_type(r.string(s, "step_type", sw, std::string(staircase::step_type_name(sc.step_type)), {"lin", "log", "db"}));
  sc.min_level = r.number(s, "min", sw, sc.min_level, 0.0, 1000);
  sc.max_level = r.number(s, "max", sw, sc.max_level, 0.0, 1000);
  sc.max_reversals = r.integer(s, "reversals", sw, sc.max_reversals, 0, 100000);
  sc.max_trials = r.integer(s, "trials", sw, sc.max_trials, 0, 100000);
  sc.termination = staircase::termination_for(sc.max_reversals, sc.max_trials);
  sc.discard_reversals = r.integer(s, "discard", sw, sc.discard_reversals, 0, 10000);
  sc.estimate_reversals = r.integer(s, "last", sw, sc.estimate_reversals, 0, 10000);
  sc.initial_one_up_one_down = r.boolean(s, "initial_1up1down", sw, sc.initial_one_up_one_down);
  check_level(r, s, "condition.staircase.max", k, sc.max_level);
  try {
    sc.validate();
    if (k.two_staircases) { auto low = sc; low.start = k.low_start; low.validate(); }
  } catch (const std::invalid_argument& e) {
    r.fail(s, "condition.staircase", e.what());
  }
}

// A QUEST+ grid: a list of values, or a table {from, to, count} or {values}, either with `prior`.
staircase::ParameterGrid read_grid(const Reader& r, const toml::table& q, const char* key, const std::string& where, bool required,
                                   staircase::ParameterGrid fallback) {
  const toml::node* n = q.get(key);
  if (!n) {
    if (required) r.fail_line(q.source().begin.line, where + key, "missing: give a list of values or {from, to, count}");
    return fallback;
  }
  staircase::ParameterGrid g;
  if (!n->is_table()) {
    g.values = r.numbers(q, key, where);
    return g;
  }
  const toml::table& t = *n->as_table();
  const std::string w = where + key + ".";
  r.only(t, where + key, {"from", "to", "count", "values", "prior"});
  if (t.get("values")) {
    g.values = r.numbers(t, "values", w);
  } else {
    const double from = r.number(t, "from", w, 0, -1e6, 1e6, true), to = r.number(t, "to", w, 0, -1e6, 1e6, true);
    const int count = r.integer(t, "count", w, 0, 1, 100000);
    if (count == 0) r.fail_line(t.source().begin.line, w + "count", "missing");
    g.values = staircase::linear_grid(from, to, count);
  }
  g.prior = r.numbers(t, "prior", w);
  return g;
}

// [condition.quest]: the QUEST+ model and its grids. Studies present magnitudes, so the stimuli
// are levels >= 0 and a Weibull is on the linear scale.
void read_quest(const Reader& r, const toml::table& q, const StudyConfig& c, Condition& k) {
  const std::string w = "condition.quest.";
  r.only(q, "condition.quest", {"model", "stimuli", "threshold", "intercept", "slope", "guess", "criterion", "lapse", "target",
                                "selection", "best_n", "max_repeats", "trials", "stop_sd", "min_trials", "threads"});
  staircase::QuestPlusConfig qc;
  const bool yes_no = c.task == core::Task::YesNo;
  const std::string model = r.string(q, "model", w, yes_no ? "sdt-linear" : "weibull");
  try {
    qc.family = staircase::parse_quest_family(model);
  } catch (const std::invalid_argument& e) {
    r.fail(*q.get("model"), w + "model", std::string(e.what()) + " (or sdt-line)");
  }
  const bool sdt = core::traits(qc.family).sdt;
  if (sdt && !yes_no) r.fail(*q.get("model"), w + "model", model + " is the yes/no model; a 2AFC study takes a sigmoid family");
  const std::vector<const char*> foreign = sdt ? std::vector<const char*>{"threshold", "guess", "target"} : std::vector<const char*>{"intercept", "criterion"};
  for (const char* key : foreign)
    if (const toml::node* n = q.get(key)) r.fail(*n, w + key, std::string("does not belong to the ") + model + " model");
  if (!yes_no)
    if (const toml::node* n = q.get("guess")) r.fail(*n, w + "guess", "a 2AFC study guesses at 0.5");
  qc.stimuli = read_grid(r, q, "stimuli", w, true, {}).values;
  qc.threshold = read_grid(r, q, sdt ? "intercept" : "threshold", w, true, {});
  qc.slope = read_grid(r, q, "slope", w, true, {});
  qc.guess = read_grid(r, q, sdt ? "criterion" : "guess", w, sdt || yes_no, {{0.5}, {}});
  qc.lapse = read_grid(r, q, "lapse", w, false, qc.lapse);
  qc.target_probability = r.number(q, "target", w, qc.target_probability, 0.0, 1.0);
  qc.target_dprime = c.target_dprime;
  qc.selection = staircase::parse_quest_selection(r.string(q, "selection", w, "min-entropy", {"min-entropy", "min-n-entropy", "min-variance"}));
  qc.best_n = r.integer(q, "best_n", w, qc.best_n, 1, 1000);
  qc.max_repeats = r.integer(q, "max_repeats", w, qc.max_repeats, 0, 1000);
  qc.max_trials = r.integer(q, "trials", w, qc.max_trials, 0, 100000);
  qc.stop_sd = r.number(q, "stop_sd", w, qc.stop_sd, 0.0, 100.0);
  qc.min_trials = r.integer(q, "min_trials", w, qc.min_trials, 0, 100000);
  qc.threads = r.one_of(q, "threads", w, qc.threads, {1, 2});
  for (double v : qc.stimuli) {
    if (v < 0) r.fail(*q.get("stimuli"), w + "stimuli", "levels are magnitudes (>= 0)");
    check_level(r, *q.get("stimuli"), w + "stimuli", k, v);
  }
  try {
    qc.validate();
  } catch (const std::invalid_argument& e) {
    r.fail(q, "condition.quest", e.what());
  }
  k.quest = std::move(qc);
}

Condition read_condition(const Reader& r, const toml::table& t, const StudyConfig& c, std::set<std::string>& ids) {
  const std::string w = "condition.";
  r.only(t, "condition", {"id", "error", "direction", "render", "method", "staircase", "quest", "observer", "stop_ci_width", "levels",
                          "repeats", "composite", "threshold_scale"});
  Condition k;
  k.id = r.string(t, "id", w, "", {}, true);
  if (!logging::valid_participant_id(k.id)) r.fail(*t.get("id"), "condition.id", "letters, digits, '-' and '_' only");
  if (!ids.insert(k.id).second) r.fail(*t.get("id"), "condition.id", "'" + k.id + "' is used twice");
  try {
    k.variety = stimulus::parse_variety(r.string(t, "error", w, "", {}, true));
    if (k.variety == stimulus::ErrorVariety::None) throw std::invalid_argument("error 'none' is not a condition's error");
  } catch (const std::invalid_argument& e) {
    r.fail(*t.get("error"), w + "error", std::string(e.what()) + " (give " + stimulus::variety_names() + ")");
  }
  try {
    k.sign = stimulus::parse_direction(k.variety, r.string(t, "direction", w, "", {}, true));
  } catch (const std::invalid_argument& e) {
    r.fail(*t.get("direction"), w + "direction", e.what());
  }
  k.render = core::parse_render(r.string(t, "render", w, "human", {"human", "sphere"}));
  read_composite(r, t, k);
  if (t.contains("observer")) k.observer = read_observer(r, t, w, false);
  k.threshold_scale = r.number(t, "threshold_scale", w, k.threshold_scale, 0.01, 100.0);
  k.stop_ci_width = r.number(t, "stop_ci_width", w, k.stop_ci_width, 0.0, 100.0);
  k.fixed_levels = r.numbers(t, "levels", w);
  for (double v : k.fixed_levels) {
    if (v < 0) r.fail(*t.get("levels"), "condition.levels", "levels are magnitudes (>= 0)");
    check_level(r, *t.get("levels"), "condition.levels", k, v);
  }
  k.repeats = r.integer(t, "repeats", w, k.repeats, 0, 10000);
  if (!k.fixed_levels.empty() && k.repeats == 0) r.fail(*t.get("levels"), "condition.repeats", "give repeats with levels");
  const bool quest = r.string(t, "method", w, "staircase", {"staircase", "quest+"}) == "quest+";
  const toml::table* s = r.table(t, "staircase", w);
  const toml::table* q = r.table(t, "quest", w);
  if (quest) {
    if (!q) r.fail(t, "condition.quest", "missing: method = \"quest+\" needs its grids in [condition.quest]");
    if (s) r.fail(*t.get("staircase"), "condition.staircase", "a quest+ condition has no staircase");
    if (!k.fixed_levels.empty()) r.fail(*t.get("levels"), "condition.levels", "a quest+ condition has no fixed levels");
    read_quest(r, *q, c, k);
    return k;
  }
  if (q) r.fail(*t.get("quest"), "condition.quest", "give method = \"quest+\" to use it");
  if (!s && k.fixed_levels.empty()) r.fail(t, "condition.staircase", "missing: give a staircase, fixed levels or method = \"quest+\"");
  if (s) read_staircase(r, *s, k);
  return k;
}

void read_conditions(const Reader& r, const toml::table& root, StudyConfig& c) {
  const toml::node* conds = root.get("condition");
  if (!conds || !conds->is_array_of_tables()) r.fail_line(1, "condition", "missing: give at least one [[condition]]");
  std::set<std::string> ids;
  for (const toml::node& n : *conds->as_array()) c.conditions.push_back(read_condition(r, *n.as_table(), c, ids));
}

void read_training_and_breaks(const Reader& r, const toml::table& root, StudyConfig& c) {
  if (const toml::table* t = r.table(root, "training", "")) {
    r.only(*t, "training", {"trials", "error_fraction", "feedback"});
    c.training_feedback = r.boolean(*t, "feedback", "training.", c.training_feedback);
    c.training_trials = r.integer(*t, "trials", "training.", c.training_trials, 0, 1000);
    c.training_error_fraction = r.number(*t, "error_fraction", "training.", c.training_error_fraction, 0.0, 1.0);
  }
  if (const toml::table* t = r.table(root, "breaks", "")) {
    r.only(*t, "breaks", {"every", "enabled"});
    c.block_trials = r.integer(*t, "every", "breaks.", c.block_trials, 5, 100000);
    c.breaks = r.boolean(*t, "enabled", "breaks.", c.breaks);
  }
}

void read_display(const Reader& r, const toml::table& root, StudyConfig& c) {
  const toml::table* t = r.table(root, "display", "");
  if (!t) return;
  r.only(*t, "display", {"width", "height", "fullscreen", "monitor", "content_rate", "sphere_radius", "repeat_dropped", "max_put_backs", "timing_check",
                         "blur_samples", "msaa", "shadow_size"});
  c.blur_samples = r.one_of(*t, "blur_samples", "display.", c.blur_samples, {1, 2, 4});
  c.msaa = r.one_of(*t, "msaa", "display.", c.msaa, {0, 1, 2, 4, 8, 16});
  c.shadow_size = r.integer(*t, "shadow_size", "display.", c.shadow_size, 64, 8192);
  c.width = r.integer(*t, "width", "display.", c.width, 160, 8192);
  c.height = r.integer(*t, "height", "display.", c.height, 120, 8192);
  c.fullscreen = r.boolean(*t, "fullscreen", "display.", c.fullscreen);
  c.monitor = r.integer(*t, "monitor", "display.", c.monitor, 0, 16);
  c.content_rate = r.number(*t, "content_rate", "display.", c.content_rate, 1.0, 240.0);
  c.sphere_radius = r.number(*t, "sphere_radius", "display.", c.sphere_radius, 0.01, 1.0);
  c.repeat_dropped = r.boolean(*t, "repeat_dropped", "display.", c.repeat_dropped);
  constexpr core::NameTable<TimingPolicy, 3> kTimingNames{
      {{TimingPolicy::Warn, "warn"}, {TimingPolicy::Refuse, "refuse"}, {TimingPolicy::Off, "off"}}};
  c.timing_check = core::parse_name(kTimingNames, r.string(*t, "timing_check", "display.", "warn", {"warn", "refuse", "off"}), "timing_check");
  c.max_put_backs = r.integer(*t, "max_put_backs", "display.", c.max_put_backs, 0, 100);
}

// [instructions]: each key a screen's text, a string or a list of lines.
void read_instructions(const Reader& r, const toml::table& root, StudyConfig& c) {
  const toml::table* t = r.table(root, "instructions", "");
  if (!t) return;
  for (const auto& [key, node] : *t) {
    const std::string name(key.str());
    const std::vector<std::string>& names = participant_text_names();
    if (std::find(names.begin(), names.end(), name) == names.end()) {
      std::string list;
      for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
      r.fail(node, "instructions." + name, "unknown screen (the screens are " + list + ")");
    }
    std::vector<std::string> lines;
    if (auto s = node.value_exact<std::string>()) lines.push_back(*s);
    else if (const toml::array* a = node.as_array()) {
      for (const toml::node& e : *a) {
        auto s = e.value_exact<std::string>();
        if (!s) r.fail(e, "instructions." + name, "must hold strings (one per line)");
        lines.push_back(*s);
      }
    } else {
      r.fail(node, "instructions." + name, "must be a string or a list of lines");
    }
    if (lines.empty() || lines.size() > 16) r.fail(node, "instructions." + name, "must have 1 to 16 lines");
    c.instructions[name] = std::move(lines);
  }
}

// compare = [["A", "B"], ...]: pairs of distinct condition ids.
void read_comparisons(const Reader& r, const toml::table& root, StudyConfig& c) {
  const toml::node* n = root.get("compare");
  if (!n) return;
  const toml::array* pairs = n->as_array();
  if (!pairs) r.fail(*n, "compare", "must be a list of pairs of condition ids, [[\"A\", \"B\"]]");
  for (const toml::node& e : *pairs) {
    const toml::array* pair = e.as_array();
    std::optional<std::string> a, b;
    if (pair && pair->size() == 2) { a = (*pair)[0].value_exact<std::string>(); b = (*pair)[1].value_exact<std::string>(); }
    if (!a || !b) r.fail(e, "compare", "each entry is a pair of condition ids, [\"A\", \"B\"]");
    for (const std::string& id : {*a, *b})
      if (std::none_of(c.conditions.begin(), c.conditions.end(), [&](const Condition& k) { return k.id == id; }))
        r.fail(e, "compare", "no condition '" + id + "'");
    if (*a == *b) r.fail(e, "compare", "'" + *a + "' compared with itself");
    c.comparisons.emplace_back(*a, *b);
  }
}

// [check]: check-design's tolerances.
void read_check(const Reader& r, const toml::table& root, StudyConfig& c) {
  const toml::table* t = r.table(root, "check", "");
  if (!t) return;
  r.only(*t, "check", {"max_bias", "max_sd", "min_coverage"});
  c.check.max_bias = r.number(*t, "max_bias", "check.", c.check.max_bias, 0.0, 1e6);
  c.check.max_sd = r.number(*t, "max_sd", "check.", c.check.max_sd, 0.0, 1e6);
  c.check.min_coverage = r.number(*t, "min_coverage", "check.", c.check.min_coverage, 0.0, 1.0);
}

void read_simulation_and_analysis(const Reader& r, const toml::table& root, StudyConfig& c) {
  if (const toml::table* t = r.table(root, "simulation", "")) {
    r.only(*t, "simulation", {"observer", "spread", "criterion", "criterion_spread", "sphere_threshold_scale", "metric_noise"});
    c.criterion_spread = r.number(*t, "criterion_spread", "simulation.", c.criterion_spread, 0.0, 5.0);
    c.sphere_threshold_scale = r.number(*t, "sphere_threshold_scale", "simulation.", c.sphere_threshold_scale, 0.01, 100.0);
    c.observer = read_observer(r, *t, "simulation.", true);
    c.observer_spread = r.number(*t, "spread", "simulation.", c.observer_spread, 0.0, 2.0);
    c.criterion = r.number(*t, "criterion", "simulation.", c.criterion, -5.0, 5.0);
    c.metric_noise = r.number(*t, "metric_noise", "simulation.", c.metric_noise, 0.0, 10.0);
  }
  if (const toml::table* t = r.table(root, "analysis", "")) {
    r.only(*t, "analysis", {"target_dprime", "bootstrap"});
    c.target_dprime = r.number(*t, "target_dprime", "analysis.", c.target_dprime, 0.01, 5.0);
    c.running_fit_bootstrap = r.integer(*t, "bootstrap", "analysis.", c.running_fit_bootstrap, 20, 100000);
  }
}

// toml++ up to 3.3.0 (Debian 12's) reaches undefined behaviour (an "unreachable" switch default)
// when it asks whether one of some code points is whitespace: outside strings, after a backslash
// in a string, after a line-ending backslash in a multi-line string (upstream issue #295, fixed
// after 3.3.0). Fuzzing found each of these. The code points are those that
// is_non_ascii_horizontal_whitespace in toml++'s unicode_autogenerated.h sends to that default:
// its table cells of 0x3FA code points from U+00A0 whose bit is clear and that have no case.
bool toml_misreads(unsigned cp) {
  if (cp < 0xA0 || cp > 0xFEFF || cp == 0xA0 || cp == 0x3000 || cp == 0xFEFF) return false;
  const unsigned cell = (cp - 0xA0) / 0x3FA;
  if ((1ull << cell) & 0x7FFFFFFFFFFFF75Eull) return false;
  return cell != 5 && cell != 7;
}

// Such characters are refused anywhere, before the text is parsed; in a string, write one as a
// \u escape.
void refuse_toml_hazards(const std::string& text, const std::string& file) {
#if TOML_LIB_MAJOR < 3 || (TOML_LIB_MAJOR == 3 && TOML_LIB_MINOR <= 3)
  int line = 1;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c == '\n') ++line;
    if (c < 0xC2 || c > 0xEF || i + (c < 0xE0 ? 2 : 3) > text.size()) continue;  // not the lead byte of a 2- or 3-byte character
    const std::size_t n = c < 0xE0 ? 2 : 3;
    unsigned cp = c & (n == 2 ? 0x1Fu : 0x0Fu);
    for (std::size_t k = 1; k < n; ++k) cp = (cp << 6) | (static_cast<unsigned char>(text[i + k]) & 0x3Fu);
    if (toml_misreads(cp)) {
      char u[8];
      std::snprintf(u, sizeof u, "U+%04X", cp);
      throw ConfigError(file + ":" + std::to_string(line) + ": the character " + u +
                        " is refused (Debian's TOML library misreads it); in a string, write it as \\u" + std::string(u + 2));
    }
  }
#else
  (void)text;
  (void)file;
#endif
}

}  // namespace

StudyConfig parse_config(const std::string& text, const std::filesystem::path& path) {
  Reader r{path.string()};
  refuse_toml_hazards(text, path.string());
  toml::table root;
  try {
    root = toml::parse(text, path.string());
  } catch (const toml::parse_error& e) {
    throw ConfigError(path.string() + ":" + std::to_string(e.source().begin.line) + ": " + std::string(e.description()));
  }
  StudyConfig c;
  c.path = path;
  c.text = text;
  r.only(root, "", {"study", "task", "motions", "condition", "staircase_order", "training", "breaks", "display", "simulation", "analysis",
                    "check", "instructions", "compare"});
  read_study(r, root, c);
  read_task(r, root, c);
  read_motions(r, root, path, c);
  c.order = staircase::parse_order(r.string(root, "staircase_order", "", std::string(staircase::order_name(c.order)),
                                            {"sequential", "random", "fully-random"}));
  read_simulation_and_analysis(r, root, c);  // before the conditions: QUEST+ aims at the target d'
  read_conditions(r, root, c);
  read_training_and_breaks(r, root, c);
  read_display(r, root, c);
  read_check(r, root, c);
  read_instructions(r, root, c);
  read_comparisons(r, root, c);
  return c;
}

StudyConfig load_config(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw ConfigError(path.string() + ": no such file");
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_config(ss.str(), path);
}

const char* response_scheme_name(ResponseScheme s) {
  switch (s) {
    case ResponseScheme::Rating: return "rating";
    case ResponseScheme::YesNoConfidence: return "yesno+confidence";
    case ResponseScheme::TwoInterval: return "2afc";
    case ResponseScheme::YesNo: break;
  }
  return "yesno";
}

}  // namespace ballistic::experiment
