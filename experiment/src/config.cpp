#include "ballistic/experiment/config.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <set>
#include <sstream>

#include <toml++/toml.h>

#include "ballistic/core/constants.h"
#include "ballistic/core/file_read.h"
#include "ballistic/core/names.h"
#include "ballistic/core/normal.h"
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

  std::int64_t whole(const toml::table& t, const char* key, const std::string& where, std::int64_t fallback, std::int64_t lo,
                     std::int64_t hi) const {
    const toml::node* n = t.get(key);
    if (!n) return fallback;
    auto i = n->value_exact<int64_t>();
    if (!i) fail(*n, where + key, "must be a whole number");
    if (*i < lo || *i > hi) fail(*n, where + key, "must lie in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return *i;
  }
  int integer(const toml::table& t, const char* key, const std::string& where, int fallback, int lo, int hi) const {
    return static_cast<int>(whole(t, key, where, fallback, lo, hi));
  }

  bool boolean(const toml::table& t, const char* key, const std::string& where, bool fallback) const {
    const toml::node* n = t.get(key);
    if (!n) return fallback;
    auto b = n->value_exact<bool>();
    if (!b) fail(*n, where + key, "must be true or false");
    return *b;
  }

  std::string string(const toml::table& t, const char* key, const std::string& where, const std::string& fallback,
                     bool required = false) const {
    const toml::node* n = t.get(key);
    if (!n) {
      if (required) fail_line(t.source().begin.line, where + key, "missing");
      return fallback;
    }
    auto s = n->value_exact<std::string>();
    if (!s) fail(*n, where + key, "must be a string");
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

// One key of a TOML table, written once: its name and how it is read into the config, checked,
// with the table's prefix (`where`, "task." say) in every message. The field's own initialiser
// in config.h is its default: a key that is absent leaves it.
struct Key {
  const char* name;
  std::function<void(const Reader&, const toml::table&, const std::string& where)> read;
};

// Refuses a key the list does not name ("WHERE.KEY: unknown key"), then reads the keys in order.
void read_keys(const Reader& r, const toml::table& t, const std::string& where, const std::vector<Key>& keys) {
  for (const auto& entry : t) {  // no structured binding: clang 14's lambdas cannot capture one
    const std::string_view name = entry.first.str();
    if (std::none_of(keys.begin(), keys.end(), [&](const Key& key) { return name == key.name; }))
      r.fail(entry.second, where + std::string(name), "unknown key");
  }
  for (const Key& key : keys) key.read(r, t, where);
}

Key number_key(const char* name, double& out, double lo, double hi) {
  return {name, [name, &out, lo, hi](const Reader& r, const toml::table& t, const std::string& w) { out = r.number(t, name, w, out, lo, hi); }};
}
Key integer_key(const char* name, int& out, int lo, int hi) {
  return {name, [name, &out, lo, hi](const Reader& r, const toml::table& t, const std::string& w) { out = r.integer(t, name, w, out, lo, hi); }};
}
Key one_of_key(const char* name, int& out, std::vector<int> allowed) {
  return {name, [name, &out, allowed](const Reader& r, const toml::table& t, const std::string& w) {
            const int v = r.integer(t, name, w, out, *std::min_element(allowed.begin(), allowed.end()),
                                    *std::max_element(allowed.begin(), allowed.end()));
            if (std::find(allowed.begin(), allowed.end(), v) == allowed.end()) {
              std::string list;
              for (int a : allowed) list += (list.empty() ? "" : ", ") + std::to_string(a);
              r.fail(*t.get(name), w + name, "must be one of " + list);
            }
            out = v;
          }};
}
Key boolean_key(const char* name, bool& out) {
  return {name, [name, &out](const Reader& r, const toml::table& t, const std::string& w) { out = r.boolean(t, name, w, out); }};
}
Key numbers_key(const char* name, std::vector<double>& out) {
  return {name, [name, &out](const Reader& r, const toml::table& t, const std::string& w) {
            if (t.get(name)) out = r.numbers(t, name, w);
          }};
}
// An enum by the names of its table: "'x' is not one of a, b or c" for any other.
template <class E, std::size_t N>
Key choice_key(const char* name, E& out, const core::NameTable<E, N>& names) {
  return {name, [name, &out, &names](const Reader& r, const toml::table& t, const std::string& w) {
            const toml::node* n = t.get(name);
            if (!n) return;
            const std::string s = r.string(t, name, w, "");
            for (const auto& [value, text] : names)
              if (s == text) {
                out = value;
                return;
              }
            std::string list;
            for (const auto& [value, text] : names) list += (list.empty() ? "" : ", ") + std::string(text);
            r.fail(*n, w + name, "'" + s + "' is not one of " + list);
          }};
}
// A key read or refused by other code (a nested table, a key checked before, one read with another): only
// allowed here.
Key elsewhere_key(const char* name) {
  return {name, [](const Reader&, const toml::table&, const std::string&) {}};
}
// Any other reading of a key: `read` gets the key's node (null when absent) and its full name.
Key custom_key(const char* name, std::function<void(const toml::node* node, const std::string& key)> read) {
  return {name, [name, read](const Reader&, const toml::table& t, const std::string& w) { read(t.get(name), w + name); }};
}

// A key's string parsed by `parse` (which throws std::invalid_argument naming the choices).
template <class E, class Parse>
Key parsed_key(const char* name, E& out, Parse parse) {
  return {name, [name, &out, parse](const Reader& r, const toml::table& t, const std::string& w) {
            const toml::node* n = t.get(name);
            if (!n) return;
            try {
              out = parse(r.string(t, name, w, ""));
            } catch (const std::invalid_argument& e) {
              r.fail(*n, w + name, e.what());
            }
          }};
}

}  // namespace

namespace {
// `composite = { horizontal = H, vertical = V }`: a composite condition's parts per unit level.
void read_composite(const Reader& r, const toml::table& t, Condition& k) {
  const toml::table* w = r.table(t, "composite", "condition.");
  if (!w) return;
  if (!stimulus::traits(k.variety).two_parts()) r.fail(*t.get("composite"), "condition.composite", "only for a two-part error (composite)");
  read_keys(r, *w, "condition.composite.", {number_key("horizontal", k.composite_horizontal, -10.0, 10.0),
                                             number_key("vertical", k.composite_vertical, -10.0, 10.0)});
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
  read_keys(r, *study, "study.", {
      custom_key("name", [&](const toml::node*, const std::string& key) {
        c.name = r.string(*study, "name", "study.", "", true);
        if (!logging::valid_participant_id(c.name)) r.fail(*study->get("name"), key, std::string(logging::id_rule()) + " only");
      }),
      custom_key("seed", [&](const toml::node*, const std::string&) {
        c.seed = static_cast<std::uint64_t>(r.whole(*study, "seed", "study.", static_cast<std::int64_t>(c.seed), 0, 9000000000000000));
      }),
      integer_key("max_trials", c.max_trials, 1, 100000),
      custom_key("completion_url", [&](const toml::node* n, const std::string& key) {
        if (!n) return;
        c.completion_url = r.string(*study, "completion_url", "study.", "", true);
        const std::string& u = c.completion_url;
        const bool web = u.rfind("https://", 0) == 0 || u.rfind("http://", 0) == 0;
        if (!web || u.size() > 2000 || u.find_first_of(" \"<>\\") != std::string::npos)
          r.fail(*study->get("completion_url"), key, "an http:// or https:// address without spaces, quotes or angle brackets");
      }),
  });
}

constexpr core::NameTable<ResponseScheme, 4> kResponseNames{{{ResponseScheme::YesNo, "yesno"},
                                                              {ResponseScheme::Rating, "rating"},
                                                              {ResponseScheme::YesNoConfidence, "yesno+confidence"},
                                                              {ResponseScheme::TwoInterval, "2afc"}}};
constexpr core::NameTable<ResponseScheme, 3> kYesNoResponseNames{{kResponseNames[0], kResponseNames[1], kResponseNames[2]}};
constexpr core::NameTable<ResponseScheme, 1> kTwoIntervalResponseNames{{kResponseNames[3]}};
constexpr core::NameTable<bool, 2> kIntervalNames{{{false, "same-source"}, {true, "different-sources"}}};

void read_task(const Reader& r, const toml::table& root, StudyConfig& c) {
  const toml::table* t = r.table(root, "task", "");
  if (!t) return;
  if (const toml::node* old = t->get("rating"))
    r.fail(*old, "task.rating", "replaced by response = \"rating\" (the paper's one 0-9 scale) or \"yesno+confidence\" (E/N, then how sure)");
  double catch_proportion = NAN;
  read_keys(r, *t, "task.", {
      parsed_key("kind", c.task, core::parse_task),
      custom_key("response", [&](const toml::node*, const std::string&) {
        c.response = c.task == core::Task::TwoInterval ? ResponseScheme::TwoInterval : ResponseScheme::YesNo;
        if (c.task == core::Task::TwoInterval) choice_key("response", c.response, kTwoIntervalResponseNames).read(r, *t, "task.");
        else choice_key("response", c.response, kYesNoResponseNames).read(r, *t, "task.");
      }),
      number_key("min_rt", c.min_rt, 0.0, 10.0),
      boolean_key("reject_fast", c.reject_fast),
      number_key("catch_proportion", catch_proportion, 0.0, 0.9),
      choice_key("intervals", c.different_sources, kIntervalNames),
  });
  if (c.task == core::Task::TwoInterval) c.catch_proportion = std::isnan(catch_proportion) ? 0.0 : catch_proportion;
  else if (!std::isnan(catch_proportion)) c.catch_proportion = catch_proportion;
  if (c.task == core::Task::TwoInterval && c.catch_proportion > 0) r.fail(*t, "task.catch_proportion", "two-interval tasks have no catch trials");
  if (c.task == core::Task::YesNo && c.catch_proportion <= 0) r.fail(*t, "task.catch_proportion", "yes/no needs catch trials for the false-alarm rate");
  if (c.different_sources && c.task != core::Task::TwoInterval)
    r.fail(*t->get("intervals"), "task.intervals", "\"different-sources\" is for two-interval tasks (kind = \"2afc\")");
}

constexpr core::NameTable<bool, 2> kGravityLevelNames{{{false, "constant"}, {true, "from-source"}}};

void read_motions(const Reader& r, const toml::table& root, const std::filesystem::path& path, StudyConfig& c) {
  if (const toml::table* t = r.table(root, "motions", "")) {
    read_keys(r, *t, "motions.", {
        custom_key("builtin", [&](const toml::node*, const std::string& key) {
          for (double v : r.numbers(*t, "builtin", "motions.")) {
            if (v != std::floor(v) || v < 1 || v > 7) r.fail(*t->get("builtin"), key, "built-in jumps are numbered 1 to 7");
            c.builtin_motions.push_back(static_cast<int>(v));
          }
        }),
        custom_key("files", [&](const toml::node* f, const std::string& key) {
          if (!f) return;
          const toml::array* a = f->as_array();
          if (!a) r.fail(*f, key, "must be a list of paths");
          for (const toml::node& e : *a) {
            auto s = e.value_exact<std::string>();
            if (!s) r.fail(e, key, "must hold strings");
            std::filesystem::path p(*s);
            if (p.is_relative()) p = path.parent_path() / p;
            c.motion_files.push_back(p);
          }
        }),
        parsed_key("deseam", c.deseam, stimulus::parse_deseam),
        choice_key("gravity_levels", c.gravity_from_source, kGravityLevelNames),
    });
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
  staircase::StaircaseConfig& sc = k.staircase;
  read_keys(r, s, sw, {
      parsed_key("rule", sc.rule, staircase::parse_rule),
      custom_key("start", [&](const toml::node*, const std::string&) { sc.start = r.number(s, "start", sw, 0, 0, 1000, true); }),
      custom_key("low_start", [&](const toml::node* n, const std::string&) {
        if (n) { k.two_staircases = true; k.low_start = r.number(s, "low_start", sw, 0, 0, 1000); }
      }),
      numbers_key("steps", sc.steps),
      numbers_key("up_steps", sc.up_steps),
      numbers_key("down_steps", sc.down_steps),
      parsed_key("step_type", sc.step_type, staircase::parse_step_type),
      number_key("min", sc.min_level, 0.0, 1000),
      number_key("max", sc.max_level, 0.0, 1000),
      integer_key("reversals", sc.max_reversals, 0, 100000),
      integer_key("trials", sc.max_trials, 0, 100000),
      integer_key("discard", sc.discard_reversals, 0, 10000),
      integer_key("last", sc.estimate_reversals, 0, 10000),
      boolean_key("initial_1up1down", sc.initial_one_up_one_down),
  });
  sc.termination = staircase::termination_for(sc.max_reversals, sc.max_trials);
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
  double from = NAN, to = NAN;
  int count = 0;
  read_keys(r, t, w, {number_key("from", from, -1e6, 1e6), number_key("to", to, -1e6, 1e6), integer_key("count", count, 1, 100000),
                      numbers_key("values", g.values), numbers_key("prior", g.prior)});
  if (t.get("values")) return g;
  for (const auto& [name, missing] : {std::pair{"from", std::isnan(from)}, {"to", std::isnan(to)}, {"count", count == 0}})
    if (missing) r.fail_line(t.source().begin.line, w + name, "missing");
  g.values = staircase::linear_grid(from, to, count);
  return g;
}

// [condition.quest]: the QUEST+ model and its grids. Studies present magnitudes, so the stimuli
// are levels >= 0 and a Weibull is on the linear scale.
void read_quest(const Reader& r, const toml::table& q, const StudyConfig& c, Condition& k) {
  const std::string w = "condition.quest.";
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
  const auto grid = [&](const char* key, staircase::ParameterGrid& out, bool required) {
    return custom_key(key, [&, key, required](const toml::node*, const std::string&) { out = read_grid(r, q, key, w, required, out); });
  };
  staircase::ParameterGrid stimuli;
  read_keys(r, q, w, {
      elsewhere_key("model"),
      grid("stimuli", stimuli, true),
      sdt ? elsewhere_key("threshold") : grid("threshold", qc.threshold, true),
      sdt ? grid("intercept", qc.threshold, true) : elsewhere_key("intercept"),
      grid("slope", qc.slope, true),
      sdt ? elsewhere_key("guess") : grid("guess", qc.guess, yes_no),
      sdt ? grid("criterion", qc.guess, true) : elsewhere_key("criterion"),
      grid("lapse", qc.lapse, false),
      number_key("target", qc.target_probability, 0.0, 1.0),
      parsed_key("selection", qc.selection, staircase::parse_quest_selection),
      integer_key("best_n", qc.best_n, 1, 1000),
      integer_key("max_repeats", qc.max_repeats, 0, 1000),
      integer_key("trials", qc.max_trials, 0, 100000),
      number_key("stop_sd", qc.stop_sd, 0.0, 100.0),
      integer_key("min_trials", qc.min_trials, 0, 100000),
      one_of_key("threads", qc.threads, {1, 2}),
  });
  qc.stimuli = stimuli.values;
  qc.target_dprime = c.target_dprime.value_or(core::kPaperTargetDprime);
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

constexpr core::NameTable<bool, 2> kMethodNames{{{false, "staircase"}, {true, "quest+"}}};

// A condition's keys but its staircase and quest tables, read in order (the error before its
// direction, the composite parts before the levels they scale).
void read_condition_keys(const Reader& r, const toml::table& t, std::set<std::string>& ids, Condition& k, bool& quest) {
  const std::string w = "condition.";
  read_keys(r, t, w, {
      custom_key("id", [&](const toml::node*, const std::string& key) {
        k.id = r.string(t, "id", w, "", true);
        if (!logging::valid_participant_id(k.id)) r.fail(*t.get("id"), key, std::string(logging::id_rule()) + " only");
        if (!ids.insert(k.id).second) r.fail(*t.get("id"), key, "'" + k.id + "' is used twice");
      }),
      custom_key("error", [&](const toml::node*, const std::string& key) {
        try {
          k.variety = stimulus::parse_variety(r.string(t, "error", w, "", true));
          if (k.variety == stimulus::ErrorVariety::None) throw std::invalid_argument("error 'none' is not a condition's error");
        } catch (const std::invalid_argument& e) {
          r.fail(*t.get("error"), key, std::string(e.what()) + " (give " + stimulus::variety_names() + ")");
        }
      }),
      custom_key("direction", [&](const toml::node*, const std::string& key) {
        try {
          k.sign = stimulus::parse_direction(k.variety, r.string(t, "direction", w, "", true));
        } catch (const std::invalid_argument& e) {
          r.fail(*t.get("direction"), key, e.what());
        }
      }),
      parsed_key("render", k.render, core::parse_render),
      custom_key("composite", [&](const toml::node*, const std::string&) { read_composite(r, t, k); }),
      custom_key("observer", [&](const toml::node* n, const std::string&) {
        if (n) k.observer = read_observer(r, t, w, false);
      }),
      number_key("threshold_scale", k.threshold_scale, 0.01, 100.0),
      number_key("stop_ci_width", k.stop_ci_width, 0.0, 100.0),
      custom_key("levels", [&](const toml::node* n, const std::string& key) {
        k.fixed_levels = r.numbers(t, "levels", w);
        for (double v : k.fixed_levels) {
          if (v < 0) r.fail(*n, key, "levels are magnitudes (>= 0)");
          check_level(r, *n, key, k, v);
        }
      }),
      integer_key("repeats", k.repeats, 0, 10000),
      choice_key("method", quest, kMethodNames),
      elsewhere_key("staircase"),
      elsewhere_key("quest"),
  });
  if (!k.fixed_levels.empty() && k.repeats == 0) r.fail(*t.get("levels"), "condition.repeats", "give repeats with levels");
}

Condition read_condition(const Reader& r, const toml::table& t, const StudyConfig& c, std::set<std::string>& ids) {
  const std::string w = "condition.";
  Condition k;
  bool quest = false;
  read_condition_keys(r, t, ids, k, quest);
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
    read_keys(r, *t, "training.", {
        boolean_key("feedback", c.training_feedback),
        integer_key("trials", c.training_trials, 0, 1000),
        number_key("error_fraction", c.training_error_fraction, 0.0, 1.0),
    });
    if (c.task == core::Task::TwoInterval && t->get("error_fraction"))
      r.fail(*t->get("error_fraction"), "training.error_fraction", "a 2AFC practice trial always has its error, in one of the two intervals");
  }
  if (const toml::table* t = r.table(root, "breaks", ""))
    read_keys(r, *t, "breaks.", {integer_key("every", c.block_trials, 5, 100000), boolean_key("enabled", c.breaks)});
}

constexpr core::NameTable<TimingPolicy, 3> kTimingNames{{{TimingPolicy::Warn, "warn"}, {TimingPolicy::Refuse, "refuse"}, {TimingPolicy::Off, "off"}}};

void read_display(const Reader& r, const toml::table& root, StudyConfig& c) {
  const toml::table* t = r.table(root, "display", "");
  if (!t) return;
  read_keys(r, *t, "display.", {
      one_of_key("blur_samples", c.blur_samples, {1, 2, 4}),
      one_of_key("msaa", c.msaa, {0, 1, 2, 4, 8, 16}),
      integer_key("shadow_size", c.shadow_size, 64, 8192),
      integer_key("width", c.width, 160, 8192),
      integer_key("height", c.height, 120, 8192),
      boolean_key("fullscreen", c.fullscreen),
      integer_key("monitor", c.monitor, 0, 16),
      number_key("content_rate", c.content_rate, 1.0, 240.0),
      number_key("sphere_radius", c.sphere_radius, 0.01, 1.0),
      boolean_key("repeat_dropped", c.repeat_dropped),
      choice_key("timing_check", c.timing_check, kTimingNames),
      integer_key("max_put_backs", c.max_put_backs, 0, 100),
  });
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
  read_keys(r, *t, "check.", {
      number_key("max_bias", c.check.max_bias, 0.0, 1e6),
      number_key("max_sd", c.check.max_sd, 0.0, 1e6),
      number_key("min_coverage", c.check.min_coverage, 0.0, 1.0),
  });
}

void read_simulation_and_analysis(const Reader& r, const toml::table& root, StudyConfig& c) {
  if (const toml::table* t = r.table(root, "simulation", ""))
    read_keys(r, *t, "simulation.", {
        number_key("criterion_spread", c.criterion_spread, 0.0, 5.0),
        number_key("sphere_threshold_scale", c.sphere_threshold_scale, 0.01, 100.0),
        custom_key("observer", [&](const toml::node*, const std::string&) { c.observer = read_observer(r, *t, "simulation.", true); }),
        number_key("spread", c.observer_spread, 0.0, 2.0),
        number_key("criterion", c.criterion, -5.0, 5.0),
        number_key("metric_noise", c.metric_noise, 0.0, 10.0),
        boolean_key("in_browser", c.simulate_in_browser),
    });
  if (const toml::table* t = r.table(root, "analysis", "")) {
    const auto optional_number = [&](const char* key, std::optional<double>& out, double lo, double hi) {
      return custom_key(key, [&, t, key, lo, hi](const toml::node* n, const std::string&) {
        if (n) out = r.number(*t, key, "analysis.", NAN, lo, hi);
      });
    };
    read_keys(r, *t, "analysis.", {
        optional_number("target_dprime", c.target_dprime, 0.01, 5.0),
        optional_number("target_probability", c.target_probability, 0.0, 1.0),
        integer_key("bootstrap", c.running_fit_bootstrap, 20, 100000),
    });
    if (c.target_dprime && c.target_probability)
      r.fail(*t->get("target_probability"), "analysis.target_probability", "give target_dprime or target_probability, not both");
    if (c.target_probability) {
      const std::string why = target_probability_problem(c.task, *c.target_probability);
      if (!why.empty())
        r.fail(*t->get("target_probability"), "analysis.target_probability",
               why + (c.task == core::Task::YesNo ? ": give target_dprime" : ""));
    }
  }
}

// The probability condition k's adaptive method converges on in 2AFC (its staircase's rule and
// final steps, or QUEST+'s target); none for fixed levels.
std::optional<double> convergence_probability(const Condition& k) {
  if (k.quest) return k.quest->family == core::Family::SignalDetectionLinear ? std::nullopt : std::optional(k.quest->target_probability);
  if (!k.fixed_levels.empty()) return std::nullopt;
  return staircase::Staircase(k.staircase).target_probability();
}

// Where the study's thresholds are read (ThresholdTarget), once its conditions are read.
void resolve_target(const Reader& r, const toml::table& root, StudyConfig& c) {
  ThresholdTarget& t = c.target;
  if (c.target_probability) {
    t = {true, *c.target_probability, "[analysis] target_probability"};
    return;
  }
  if (c.target_dprime || c.task == core::Task::YesNo) {
    t = {false, c.target_dprime.value_or(core::kPaperTargetDprime),
         c.target_dprime ? "[analysis] target_dprime" : "the paper's detection threshold (yes/no, d' = 0.25)"};
    return;
  }
  std::optional<double> p;
  const Condition* first = nullptr;
  for (const Condition& k : c.conditions) {
    const std::optional<double> mine = convergence_probability(k);
    if (!mine) continue;
    if (p && std::abs(*mine - *p) > 5e-4) {
      const toml::node* n = root.get("condition");
      r.fail_line(n ? n->source().begin.line : 1, "analysis.target_probability",
                  "conditions " + first->id + " and " + k.id + " converge on different probabilities (" + std::to_string(*p) +
                      ", " + std::to_string(*mine) + "): set [analysis] target_probability or target_dprime");
    }
    if (!p) { p = mine; first = &k; }
  }
  if (!p) {
    t = {true, 0.75, "midway between chance and certainty (2AFC with fixed levels)"};
    return;
  }
  const bool quest = first->quest.has_value();
  t = {true, *p, quest ? "QUEST+'s target" : "the probability the staircases converge on (" + staircase::rule_name(first->staircase.rule) + ")"};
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

// The fewest trials one adaptive controller runs: its trial count, or one trial per reversal it
// must see (QUEST+ with stop_sd may stop at any trial).
long long fewest_controller_trials(const Condition& k) {
  if (k.quest) return k.quest->stop_sd > 0 ? 0 : k.quest->max_trials;
  const staircase::StaircaseConfig& s = k.staircase;
  switch (s.termination) {
    case staircase::Termination::Trials: return s.max_trials;
    case staircase::Termination::Reversals: return s.max_reversals;
    case staircase::Termination::Either: return std::min(s.max_trials, s.max_reversals);
    case staircase::Termination::Both: return std::max(s.max_trials, s.max_reversals);
  }
  return 0;
}

// [study] max_trials must leave room for the whole schedule: a session cut by it would end
// before its staircases do.
void check_session_length(const Reader& r, const toml::table& root, const StudyConfig& c) {
  if (c.conditions.empty()) return;
  const int fewest = fewest_trials(c);
  if (fewest <= c.max_trials) return;
  const toml::table* study = root["study"].as_table();
  const toml::node* key = study ? study->get("max_trials") : nullptr;
  const std::string why = "the schedule takes at least " + std::to_string(fewest) + " trials (training, fixed levels and every staircase's least; "
                          "catch trials come on top), more than max_trials = " + std::to_string(c.max_trials) + ": raise it";
  if (key) r.fail(*key, "study.max_trials", why);
  r.fail_line(study ? study->source().begin.line : 1, "study.max_trials", why);
}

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
  const auto tables = [&](const char* name, auto read) {
    return custom_key(name, [read](const toml::node*, const std::string&) { read(); });
  };
  read_keys(r, root, "", {
      tables("study", [&] { read_study(r, root, c); }),
      tables("task", [&] { read_task(r, root, c); }),
      tables("motions", [&] { read_motions(r, root, path, c); }),
      parsed_key("staircase_order", c.order, staircase::parse_order),
      tables("simulation", [&] { read_simulation_and_analysis(r, root, c); }),  // before the conditions: QUEST+ aims at the target d'
      elsewhere_key("analysis"),  // read with [simulation]
      tables("condition", [&] { read_conditions(r, root, c); }),
      tables("training", [&] { read_training_and_breaks(r, root, c); }),
      elsewhere_key("breaks"),    // read with [training]
      tables("display", [&] { read_display(r, root, c); }),
      tables("check", [&] { read_check(r, root, c); }),
      tables("instructions", [&] { read_instructions(r, root, c); }),
      tables("compare", [&] { read_comparisons(r, root, c); }),
  });
  resolve_target(r, root, c);
  check_session_length(r, root, c);
  return c;
}

StudyConfig load_config(const std::filesystem::path& path) {
  std::string text;
  try {
    text = core::read_regular_file(path, {kMaxConfigBytes, "a study config"});
  } catch (const std::runtime_error& e) {
    throw ConfigError(e.what());
  }
  return parse_config(text, path);
}

int fewest_trials(const StudyConfig& c) {
  long long n = c.training_trials;
  for (const Condition& k : c.conditions) {
    if (!k.fixed_levels.empty()) n += static_cast<long long>(k.repeats) * static_cast<long long>(k.fixed_levels.size());
    else n += fewest_controller_trials(k) * (k.two_staircases && !k.quest ? 2 : 1);
  }
  return static_cast<int>(std::min<long long>(n, std::numeric_limits<int>::max()));
}

std::string target_probability_problem(core::Task task, double p) {
  if (task == core::Task::YesNo) return "a yes/no threshold is read at a d' (each participant's criterion sets their own P)";
  if (!(p > 0.5 && p < 1.0)) return "a 2AFC probability of a correct answer lies in (0.5, 1)";
  return "";
}

double ThresholdTarget::dprime(core::Task task) const {
  if (!probability) return value;
  if (task == core::Task::YesNo) return NAN;
  return std::sqrt(2.0) * core::normal_quantile(value);
}

const char* timing_policy_name(TimingPolicy p) { return core::name_of(kTimingNames, p).data(); }
const char* response_scheme_name(ResponseScheme s) { return core::name_of(kResponseNames, s).data(); }  // the table's NUL-terminated literals

}  // namespace ballistic::experiment
