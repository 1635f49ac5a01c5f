// JSON form of staircase and interleaver state (nlohmann-json; shortest round-trip numbers, so
// a restored state is bit-identical).
#include <cmath>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "ballistic/staircase/interleave.h"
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

std::string Interleaver::to_json() const {
  std::ostringstream rng;
  rng << rng_;
  json stairs = json::array();
  for (const Staircase& s : staircases_) stairs.push_back(json::parse(s.to_json()));
  return json{{"order", order_name(order_)},
              {"rng", rng.str()},
              {"round", round_},
              {"pending", pending_ ? json(*pending_) : json(nullptr)},
              {"retired", retired_},
              {"staircases", stairs}}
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
    for (const json& s : j.at("staircases")) it.staircases_.push_back(Staircase::from_json(s.dump()));
    it.retired_ = j.at("retired").get<std::vector<bool>>();
    if (it.retired_.size() != it.staircases_.size()) throw std::invalid_argument("interleaver state: bad retired list");
    const int n = static_cast<int>(it.staircases_.size());
    for (int i : it.round_) if (i < 0 || i >= n) throw std::invalid_argument("interleaver state: bad staircase index");
    if (it.pending_ && (*it.pending_ < 0 || *it.pending_ >= n)) throw std::invalid_argument("interleaver state: bad pending index");
    return it;
  });
}

}  // namespace ballistic::staircase
