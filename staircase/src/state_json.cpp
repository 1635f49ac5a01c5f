// JSON form of staircase, QUEST+, controller and interleaver state (nlohmann-json; shortest round-trip numbers, so
// a restored state is bit-identical).
#include <cmath>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "ballistic/staircase/controller.h"
#include "ballistic/staircase/interleave.h"
#include "ballistic/staircase/quest_plus.h"
#include "ballistic/staircase/staircase.h"

namespace ballistic::staircase {
namespace {

using nlohmann::json;

json bound(double v) { return std::isinf(v) ? json(nullptr) : json(v); }
double bound_from(const json& j, double infinite) { return j.is_null() ? infinite : j.get<double>(); }

json config_json(const StaircaseConfig& c) {
  return json{{"rule", rule_name(c.rule)},
              {"start", c.start},
              {"steps", c.steps},
              {"down_steps", c.down_steps},
              {"up_steps", c.up_steps},
              {"step_type", step_type_name(c.step_type)},
              {"min_level", bound(c.min_level)},
              {"max_level", bound(c.max_level)},
              {"initial_one_up_one_down", c.initial_one_up_one_down},
              {"max_reversals", c.max_reversals},
              {"max_trials", c.max_trials},
              {"termination", termination_name(c.termination)},
              {"discard_reversals", c.discard_reversals},
              {"estimate_reversals", c.estimate_reversals}};
}

StaircaseConfig config_from(const json& j) {
  StaircaseConfig c;
  c.rule = parse_rule(j.at("rule").get<std::string>());
  c.start = j.at("start").get<double>();
  c.steps = j.at("steps").get<std::vector<double>>();
  c.down_steps = j.at("down_steps").get<std::vector<double>>();
  c.up_steps = j.at("up_steps").get<std::vector<double>>();
  c.step_type = parse_step_type(j.at("step_type").get<std::string>());
  c.min_level = bound_from(j.at("min_level"), -INFINITY);
  c.max_level = bound_from(j.at("max_level"), INFINITY);
  c.initial_one_up_one_down = j.at("initial_one_up_one_down").get<bool>();
  c.max_reversals = j.at("max_reversals").get<int>();
  c.max_trials = j.at("max_trials").get<int>();
  c.termination = parse_termination(j.at("termination").get<std::string>());
  c.discard_reversals = j.at("discard_reversals").get<int>();
  c.estimate_reversals = j.at("estimate_reversals").get<int>();
  return c;
}

json grid_json(const ParameterGrid& g) { return json{{"values", g.values}, {"prior", g.prior}}; }
ParameterGrid grid_from(const json& j) {
  return {j.at("values").get<std::vector<double>>(), j.at("prior").get<std::vector<double>>()};
}

json quest_config_json(const QuestPlusConfig& c) {
  return json{{"model", core::family_name(c.family)},
              {"scale", weibull_scale_name(c.scale)},
              {"stimuli", c.stimuli},
              {"threshold", grid_json(c.threshold)},
              {"slope", grid_json(c.slope)},
              {"guess", grid_json(c.guess)},
              {"lapse", grid_json(c.lapse)},
              {"target_probability", c.target_probability},
              {"target_dprime", c.target_dprime},
              {"selection", quest_selection_name(c.selection)},
              {"best_n", c.best_n},
              {"max_repeats", c.max_repeats},
              {"seed", c.seed},
              {"max_trials", c.max_trials},
              {"stop_sd", c.stop_sd},
              {"min_trials", c.min_trials},
              {"threads", c.threads}};
}

QuestPlusConfig quest_config_from(const json& j) {
  QuestPlusConfig c;
  c.family = parse_quest_family(j.at("model").get<std::string>());
  c.scale = parse_weibull_scale(j.at("scale").get<std::string>());
  c.stimuli = j.at("stimuli").get<std::vector<double>>();
  c.threshold = grid_from(j.at("threshold"));
  c.slope = grid_from(j.at("slope"));
  c.guess = grid_from(j.at("guess"));
  c.lapse = grid_from(j.at("lapse"));
  c.target_probability = j.at("target_probability").get<double>();
  c.target_dprime = j.at("target_dprime").get<double>();
  c.selection = parse_quest_selection(j.at("selection").get<std::string>());
  c.best_n = j.at("best_n").get<int>();
  c.max_repeats = j.at("max_repeats").get<int>();
  c.seed = j.at("seed").get<std::uint64_t>();
  c.max_trials = j.at("max_trials").get<int>();
  c.stop_sd = j.at("stop_sd").get<double>();
  c.min_trials = j.at("min_trials").get<int>();
  c.threads = j.at("threads").get<int>();
  return c;
}

template <class F>
auto parsing(std::string_view what, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const json::exception& e) {
    throw std::invalid_argument(std::string(what) + " state: " + e.what());
  }
}

}  // namespace

std::string Staircase::to_json() const {
  json history = json::array();
  for (const Trial& t : history_) history.push_back({t.level, t.positive});
  return json{{"config", config_json(config_)},
              {"level", level_},
              {"positives", positives_},
              {"negatives", negatives_},
              {"last_direction", last_direction_},
              {"initial_phase", initial_phase_},
              {"trials_at_bound", trials_at_bound_},
              {"reversal_levels", reversal_levels_},
              {"reversal_trials", reversal_trials_},
              {"history", history}}
      .dump();
}

Staircase Staircase::from_json(std::string_view text) {
  return parsing("staircase", [&] {
    const json j = json::parse(text);
    Staircase s(config_from(j.at("config")));
    s.level_ = j.at("level").get<double>();
    s.positives_ = j.at("positives").get<int>();
    s.negatives_ = j.at("negatives").get<int>();
    s.last_direction_ = j.at("last_direction").get<int>();
    s.initial_phase_ = j.at("initial_phase").get<bool>();
    s.trials_at_bound_ = j.at("trials_at_bound").get<int>();
    s.reversal_levels_ = j.at("reversal_levels").get<std::vector<double>>();
    s.reversal_trials_ = j.at("reversal_trials").get<std::vector<int>>();
    if (s.reversal_trials_.size() != s.reversal_levels_.size()) throw std::invalid_argument("staircase state: reversal lists differ in length");
    for (const json& t : j.at("history")) s.history_.push_back({t.at(0).get<double>(), t.at(1).get<bool>()});
    return s;
  });
}

std::string QuestPlus::to_json() const {
  json history = json::array();
  for (const QuestObservation& o : history_) history.push_back({o.level, o.positive, o.presented});
  return json{{"config", quest_config_json(config_)}, {"history", history}}.dump();
}

// The posterior is not stored: replaying the history rebuilds it, and the generator, exactly.
QuestPlus QuestPlus::from_json(std::string_view text) {
  return parsing("quest+", [&] {
    const json j = json::parse(text);
    std::vector<QuestObservation> history;
    for (const json& o : j.at("history")) history.push_back({o.at(0).get<double>(), o.at(1).get<bool>(), o.at(2).get<bool>()});
    return replay(quest_config_from(j.at("config")), history);
  });
}

std::string Controller::to_json() const {
  const std::string state = std::visit([](const auto& c) { return c.to_json(); }, c_);
  return json{{"method", staircase() ? "levitt" : "quest+"}, {"state", json::parse(state)}}.dump();
}

Controller Controller::from_json(std::string_view text) {
  return parsing("controller", [&]() -> Controller {
    const json j = json::parse(text);
    const std::string method = j.at("method").get<std::string>();
    const std::string state = j.at("state").dump();
    if (method == "levitt") return Staircase::from_json(state);
    if (method == "quest+") return QuestPlus::from_json(state);
    throw std::invalid_argument("controller state: method '" + method + "' is not levitt or quest+");
  });
}

std::string Interleaver::to_json() const {
  std::ostringstream rng;
  rng << rng_;
  json controllers = json::array();
  for (const Controller& c : controllers_) controllers.push_back(json::parse(c.to_json()));
  return json{{"order", order_name(order_)},
              {"rng", rng.str()},
              {"round", round_},
              {"pending", pending_ ? json(*pending_) : json(nullptr)},
              {"retired", retired_},
              {"controllers", controllers}}
      .dump();
}

Interleaver Interleaver::from_json(std::string_view text) {
  return parsing("interleaver", [&] {
    const json j = json::parse(text);
    Interleaver it;
    it.order_ = parse_order(j.at("order").get<std::string>());
    std::istringstream rng(j.at("rng").get<std::string>());
    rng >> it.rng_;
    if (!rng) throw std::invalid_argument("interleaver state: bad generator state");
    it.round_ = j.at("round").get<std::vector<int>>();
    if (!j.at("pending").is_null()) it.pending_ = j.at("pending").get<int>();
    for (const json& c : j.at("controllers")) it.controllers_.push_back(Controller::from_json(c.dump()));
    it.retired_ = j.at("retired").get<std::vector<bool>>();
    if (it.retired_.size() != it.controllers_.size()) throw std::invalid_argument("interleaver state: bad retired list");
    const int n = static_cast<int>(it.controllers_.size());
    for (int i : it.round_) if (i < 0 || i >= n) throw std::invalid_argument("interleaver state: bad controller index");
    if (it.pending_ && (*it.pending_ < 0 || *it.pending_ >= n)) throw std::invalid_argument("interleaver state: bad pending index");
    return it;
  });
}

}  // namespace ballistic::staircase
