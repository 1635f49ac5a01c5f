#include "ballistic/experiment/config.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include <toml++/toml.h>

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

ErrorSpec Condition::error_at(double level) const {
  switch (variety) {
    case ErrorVariety::Horizontal: return ErrorSpec::horizontal_error(sign * level);
    case ErrorVariety::Vertical: return ErrorSpec::vertical_error(sign * level);
    case ErrorVariety::Gravity: return ErrorSpec::gravity_error(-9.8 + sign * level);
    case ErrorVariety::Composite: return ErrorSpec::composite_error(sign * level, sign * level);
    case ErrorVariety::None: break;
  }
  return ErrorSpec::none();
}

double Condition::signed_value(double level) const {
  return variety == ErrorVariety::Gravity ? -9.8 + sign * level : sign * level;
}

std::string Condition::paper_condition() const {
  switch (variety) {
    case ErrorVariety::Horizontal: return sign > 0 ? "H_accel" : "H_decel";
    case ErrorVariety::Vertical: return sign > 0 ? "V_accel" : "V_decel";
    case ErrorVariety::Gravity: return sign > 0 ? "G_decr" : "G_incr";
    default: return "";
  }
}

StudyConfig parse_config(const std::string& text, const std::filesystem::path& path) {
  Reader r{path.string()};
  toml::table root;
  try {
    root = toml::parse(text, path.string());
  } catch (const toml::parse_error& e) {
    throw ConfigError(path.string() + ":" + std::to_string(e.source().begin.line) + ": " + std::string(e.description()));
  }
  StudyConfig c;
  c.path = path;
  c.text = text;
  r.only(root, "", {"study", "task", "motions", "condition", "staircase_order", "training", "breaks", "display", "simulation", "analysis"});

  const toml::table* study = r.table(root, "study", "");
  if (!study) r.fail_line(1, "study", "missing: give [study] with a name and a seed");
  r.only(*study, "study", {"name", "seed", "max_trials"});
  c.name = r.string(*study, "name", "study.", "", {}, true);
  if (!logging::valid_participant_id(c.name)) r.fail(*study->get("name"), "study.name", "letters, digits, '-' and '_' only");
  c.seed = static_cast<std::uint64_t>(r.number(*study, "seed", "study.", 1, 0, 9e15));
  c.max_trials = r.integer(*study, "max_trials", "study.", c.max_trials, 1, 100000);

  if (const toml::table* t = r.table(root, "task", "")) {
    r.only(*t, "task", {"kind", "rating", "catch_proportion"});
    c.task = r.string(*t, "kind", "task.", "yesno", {"yesno", "2afc"}) == "2afc" ? Task::TwoInterval : Task::YesNo;
    c.rating = r.boolean(*t, "rating", "task.", false);
    c.catch_proportion = r.number(*t, "catch_proportion", "task.", c.task == Task::YesNo ? 0.3 : 0.0, 0.0, 0.9);
    if (c.task == Task::TwoInterval && c.catch_proportion > 0) r.fail(*t, "task.catch_proportion", "two-interval tasks have no catch trials");
    if (c.task == Task::YesNo && c.catch_proportion <= 0) r.fail(*t, "task.catch_proportion", "yes/no needs catch trials for the false-alarm rate");
  }
  if (const toml::table* t = r.table(root, "motions", "")) {
    r.only(*t, "motions", {"builtin", "files"});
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

  c.order = staircase::parse_order(r.string(root, "staircase_order", "", "random", {"sequential", "random", "fully-random"}));

  const toml::node* conds = root.get("condition");
  if (!conds || !conds->is_array_of_tables()) r.fail_line(1, "condition", "missing: give at least one [[condition]]");
  std::set<std::string> ids;
  for (const toml::node& n : *conds->as_array()) {
    const toml::table& t = *n.as_table();
    const std::string w = "condition.";
    r.only(t, "condition", {"id", "error", "direction", "render", "staircase", "observer", "stop_ci_width", "levels", "repeats"});
    Condition k;
    k.id = r.string(t, "id", w, "", {}, true);
    if (!logging::valid_participant_id(k.id)) r.fail(*t.get("id"), "condition.id", "letters, digits, '-' and '_' only");
    if (!ids.insert(k.id).second) r.fail(*t.get("id"), "condition.id", "'" + k.id + "' is used twice");
    k.variety = parse_variety(r.string(t, "error", w, "", {"horizontal", "vertical", "gravity", "composite"}, true));
    const std::string dir = k.variety == ErrorVariety::Gravity
                                ? r.string(t, "direction", w, "", {"decreased", "increased"}, true)
                                : r.string(t, "direction", w, "", {"acceleration", "deceleration"}, true);
    k.sign = (dir == "acceleration" || dir == "decreased") ? +1 : -1;
    k.render = r.string(t, "render", w, "human", {"human", "sphere"}) == "sphere" ? Render::Sphere : Render::Human;
    k.observer = r.string(t, "observer", w, "");
    if (!k.observer.empty() && k.observer != "paper" && k.observer != "metric") {
      try {
        staircase::parse_observer(k.observer);
      } catch (const std::invalid_argument& e) {
        r.fail(*t.get("observer"), "condition.observer", e.what());
      }
    }
    k.stop_ci_width = r.number(t, "stop_ci_width", w, 0.0, 0.0, 100.0);
    k.fixed_levels = r.numbers(t, "levels", w);
    for (double v : k.fixed_levels)
      if (v < 0) r.fail(*t.get("levels"), "condition.levels", "levels are magnitudes (>= 0)");
    k.repeats = r.integer(t, "repeats", w, 0, 0, 10000);
    if (!k.fixed_levels.empty() && k.repeats == 0) r.fail(*t.get("levels"), "condition.repeats", "give repeats with levels");
    const toml::table* s = r.table(t, "staircase", w);
    if (!s && k.fixed_levels.empty()) r.fail(t, "condition.staircase", "missing: give a staircase or fixed levels");
    if (s) {
      const std::string sw = "condition.staircase.";
      r.only(*s, "condition.staircase", {"rule", "start", "low_start", "steps", "up_steps", "down_steps", "step_type", "min", "max",
                                         "reversals", "trials", "discard", "last", "initial_1up1down"});
      staircase::StaircaseConfig& sc = k.staircase;
      try {
        sc.rule = staircase::parse_rule(r.string(*s, "rule", sw, "1-up-2-down"));
      } catch (const std::invalid_argument& e) {
        r.fail(*s->get("rule"), "condition.staircase.rule", e.what());
      }
      sc.start = r.number(*s, "start", sw, 0, 0, 1000, true);
      if (s->get("low_start")) { k.two_staircases = true; k.low_start = r.number(*s, "low_start", sw, 0, 0, 1000); }
      sc.steps = r.numbers(*s, "steps", sw);
      sc.up_steps = r.numbers(*s, "up_steps", sw);
      sc.down_steps = r.numbers(*s, "down_steps", sw);
      if (sc.steps.empty()) sc.steps = {0.1};
      sc.step_type = staircase::parse_step_type(r.string(*s, "step_type", sw, "lin", {"lin", "log", "db"}));
      sc.min_level = r.number(*s, "min", sw, 0.0, 0.0, 1000);
      sc.max_level = r.number(*s, "max", sw, 5.0, 0.0, 1000);
      sc.max_reversals = r.integer(*s, "reversals", sw, 12, 0, 100000);
      sc.max_trials = r.integer(*s, "trials", sw, 0, 0, 100000);
      sc.termination = sc.max_reversals > 0 && sc.max_trials > 0 ? staircase::Termination::Either
                       : sc.max_trials > 0                     ? staircase::Termination::Trials
                                                               : staircase::Termination::Reversals;
      sc.discard_reversals = r.integer(*s, "discard", sw, 4, 0, 10000);
      sc.estimate_reversals = r.integer(*s, "last", sw, 0, 0, 10000);
      sc.initial_one_up_one_down = r.boolean(*s, "initial_1up1down", sw, false);
      if (k.variety == ErrorVariety::Gravity && sc.max_level > 30) r.fail(*s, "condition.staircase.max", "a gravity change above 30 m/s^2 is not sane");
      if (k.variety != ErrorVariety::Gravity && sc.max_level > 5) r.fail(*s, "condition.staircase.max", "velocity errors above 5 m/s are not sane");
      try {
        sc.validate();
        if (k.two_staircases) { auto low = sc; low.start = k.low_start; low.validate(); }
      } catch (const std::invalid_argument& e) {
        r.fail(*s, "condition.staircase", e.what());
      }
    }
    c.conditions.push_back(std::move(k));
  }

  if (const toml::table* t = r.table(root, "training", "")) {
    r.only(*t, "training", {"trials", "error_fraction"});
    c.training_trials = r.integer(*t, "trials", "training.", 0, 0, 1000);
    c.training_error_fraction = r.number(*t, "error_fraction", "training.", 0.5, 0.0, 1.0);
  }
  if (const toml::table* t = r.table(root, "breaks", "")) {
    r.only(*t, "breaks", {"every", "enabled"});
    c.block_trials = r.integer(*t, "every", "breaks.", c.block_trials, 5, 100000);
    c.breaks = r.boolean(*t, "enabled", "breaks.", true);
  }
  if (const toml::table* t = r.table(root, "display", "")) {
    r.only(*t, "display", {"width", "height", "fullscreen", "monitor", "content_rate", "sphere_radius", "repeat_dropped",
                           "blur_samples", "msaa", "shadow_size"});
    c.blur_samples = r.one_of(*t, "blur_samples", "display.", c.blur_samples, {1, 2, 4});
    c.msaa = r.one_of(*t, "msaa", "display.", c.msaa, {0, 1, 2, 4, 8, 16});
    c.shadow_size = r.integer(*t, "shadow_size", "display.", c.shadow_size, 64, 8192);
    c.width = r.integer(*t, "width", "display.", c.width, 160, 8192);
    c.height = r.integer(*t, "height", "display.", c.height, 120, 8192);
    c.fullscreen = r.boolean(*t, "fullscreen", "display.", false);
    c.monitor = r.integer(*t, "monitor", "display.", 0, 0, 16);
    c.content_rate = r.number(*t, "content_rate", "display.", 30.0, 1.0, 240.0);
    c.sphere_radius = r.number(*t, "sphere_radius", "display.", 0.12, 0.01, 1.0);
    c.repeat_dropped = r.boolean(*t, "repeat_dropped", "display.", true);
  }
  if (const toml::table* t = r.table(root, "simulation", "")) {
    r.only(*t, "simulation", {"observer", "spread", "criterion", "metric_noise"});
    c.observer = r.string(*t, "observer", "simulation.", "paper");
    if (c.observer != "paper" && c.observer != "metric") {
      try {
        staircase::parse_observer(c.observer);
      } catch (const std::invalid_argument& e) {
        r.fail(*t->get("observer"), "simulation.observer", std::string(e.what()) + " (or paper, metric)");
      }
    }
    c.observer_spread = r.number(*t, "spread", "simulation.", c.observer_spread, 0.0, 2.0);
    c.criterion = r.number(*t, "criterion", "simulation.", c.criterion, -5.0, 5.0);
    c.metric_noise = r.number(*t, "metric_noise", "simulation.", c.metric_noise, 0.0, 10.0);
  }
  if (const toml::table* t = r.table(root, "analysis", "")) {
    r.only(*t, "analysis", {"target_dprime", "bootstrap"});
    c.target_dprime = r.number(*t, "target_dprime", "analysis.", 0.25, 0.01, 5.0);
    c.running_fit_bootstrap = r.integer(*t, "bootstrap", "analysis.", 200, 20, 100000);
  }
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

}  // namespace ballistic::experiment
