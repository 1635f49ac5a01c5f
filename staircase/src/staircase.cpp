#include "ballistic/staircase/staircase.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <stdexcept>

#include "ballistic/core/names.h"

namespace ballistic::staircase {

namespace {
constexpr core::NameTable<StepType, 3> kStepTypeNames{
    {{StepType::Linear, "lin"}, {StepType::Log10, "log"}, {StepType::Decibel, "db"}}};
constexpr core::NameTable<Termination, 4> kTerminationNames{{{Termination::Reversals, "reversals"},
                                                             {Termination::Trials, "trials"},
                                                             {Termination::Either, "either"},
                                                             {Termination::Both, "both"}}};
}  // namespace

std::string_view step_type_name(StepType t) { return core::name_of(kStepTypeNames, t); }
StepType parse_step_type(std::string_view s) { return core::parse_name(kStepTypeNames, s, "step type"); }
std::string_view termination_name(Termination t) { return core::name_of(kTerminationNames, t); }
Termination parse_termination(std::string_view s) { return core::parse_name(kTerminationNames, s, "termination"); }

Termination termination_for(int max_reversals, int max_trials) {
  if (max_reversals > 0 && max_trials > 0) return Termination::Either;
  return max_trials > 0 ? Termination::Trials : Termination::Reversals;
}

Rule parse_rule(std::string_view s) {
  // N-down-M-up or M-up-N-down.
  const auto bad = [&] { return std::invalid_argument("rule '" + std::string(s) + "' is not like 3-down-1-up or 1-up-3-down"); };
  std::vector<std::string_view> parts;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= s.size(); ++i)
    if (i == s.size() || s[i] == '-') { parts.push_back(s.substr(start, i - start)); start = i + 1; }
  if (parts.size() != 4) throw bad();
  Rule r{0, 0};
  for (int k = 0; k < 4; k += 2) {
    int n = 0;
    auto [end, ec] = std::from_chars(parts[k].data(), parts[k].data() + parts[k].size(), n);
    if (ec != std::errc() || end != parts[k].data() + parts[k].size()) throw bad();
    if (parts[k + 1] == "down" && r.down == 0) r.down = n;
    else if (parts[k + 1] == "up" && r.up == 0) r.up = n;
    else throw bad();
  }
  if (r.down <= 0 || r.up <= 0) throw std::invalid_argument("rule '" + std::string(s) + "': counts must be positive");
  return r;
}

std::string rule_name(const Rule& r) { return std::to_string(r.up) + "-up-" + std::to_string(r.down) + "-down"; }

double garcia_perez_ratio(int down) {
  static const double ratios[] = {0.2845, 0.5488, 0.7393, 0.8415};
  if (down < 1 || down > 4) throw std::invalid_argument("Garcia-Perez presets exist for 1- to 4-down rules");
  return ratios[down - 1];
}

namespace {
void require(bool ok, const std::string& field, const std::string& why) {
  if (!ok) throw std::invalid_argument("staircase " + field + ": " + why);
}
void check_steps(const std::vector<double>& steps, const std::string& field) {
  for (double s : steps) require(std::isfinite(s) && s > 0.0, field, "every step must be a positive number");
}
}  // namespace

void StaircaseConfig::validate() const {
  require(rule.down > 0, "rule", "down count must be positive");
  require(rule.up > 0, "rule", "up count must be positive");
  require(!steps.empty() || (!down_steps.empty() && !up_steps.empty()), "steps", "give at least one step");
  check_steps(steps, "steps");
  check_steps(down_steps, "down_steps");
  check_steps(up_steps, "up_steps");
  require(std::isfinite(start), "start", "must be a finite number");
  require(!std::isnan(min_level) && !std::isnan(max_level), "min/max", "bounds must be numbers");
  require(min_level < max_level, "min/max", "min must be below max");
  require(start >= min_level && start <= max_level, "start", "is outside [min, max]");
  if (step_type != StepType::Linear) {
    require(start > 0.0, "start", "log and dB steps need positive levels");
    require(min_level >= 0.0 || std::isinf(min_level), "min", "log and dB steps need a non-negative minimum");
  }
  require(max_reversals >= 0, "max_reversals", "must not be negative");
  require(max_trials >= 0, "max_trials", "must not be negative");
  const bool by_r = max_reversals > 0, by_t = max_trials > 0;
  switch (termination) {
    case Termination::Reversals: require(by_r, "max_reversals", "termination by reversals needs max_reversals > 0"); break;
    case Termination::Trials: require(by_t, "max_trials", "termination by trials needs max_trials > 0"); break;
    case Termination::Either:
    case Termination::Both: require(by_r && by_t, "termination", "either/both need max_reversals and max_trials > 0"); break;
  }
  require(discard_reversals >= 0, "discard_reversals", "must not be negative");
  require(estimate_reversals >= 0, "estimate_reversals", "must not be negative");
}

Staircase::Staircase(StaircaseConfig config) : config_(std::move(config)) {
  config_.validate();
  level_ = config_.start;
  initial_phase_ = config_.initial_one_up_one_down;
}

double Staircase::to_internal(double level) const {
  switch (config_.step_type) {
    case StepType::Linear: return level;
    case StepType::Log10: return std::log10(level);
    case StepType::Decibel: return 20.0 * std::log10(level);
  }
  return level;
}

double Staircase::from_internal(double x) const {
  switch (config_.step_type) {
    case StepType::Linear: return x;
    case StepType::Log10: return std::pow(10.0, x);
    case StepType::Decibel: return std::pow(10.0, x / 20.0);
  }
  return x;
}

double Staircase::step_size(int direction) const {
  const auto& list = direction < 0 ? (config_.down_steps.empty() ? config_.steps : config_.down_steps)
                                   : (config_.up_steps.empty() ? config_.steps : config_.up_steps);
  const std::size_t i = std::min<std::size_t>(reversal_levels_.size(), list.size() - 1);
  return list[i];
}

void Staircase::update(bool positive) {
  history_.push_back({level_, positive});
  if (level_ <= config_.min_level || level_ >= config_.max_level) ++trials_at_bound_;
  const int need_down = initial_phase_ ? 1 : config_.rule.down;
  const int need_up = initial_phase_ ? 1 : config_.rule.up;
  int direction = 0;
  if (positive) {
    negatives_ = 0;
    if (++positives_ >= need_down) direction = -1;
  } else {
    positives_ = 0;
    if (++negatives_ >= need_up) direction = +1;
  }
  if (direction == 0) return;
  positives_ = negatives_ = 0;
  if (last_direction_ != 0 && direction != last_direction_) {
    reversal_levels_.push_back(level_);
    reversal_trials_.push_back(trials() - 1);
    initial_phase_ = false;
  }
  last_direction_ = direction;
  // On the grid the steps make: the internal value rounded to 1e-12, so that a level reached by
  // different paths is one number (0.5 - 0.1 - 0.05 is 0.35, not 0.35000000000000003).
  const double internal = std::round((to_internal(level_) + direction * step_size(direction)) * 1e12) / 1e12;
  double next = from_internal(internal);
  level_ = std::clamp(next, config_.min_level, config_.max_level);
}

bool Staircase::finished() const {
  const bool by_r = config_.max_reversals > 0 && reversals() >= config_.max_reversals;
  const bool by_t = config_.max_trials > 0 && trials() >= config_.max_trials;
  switch (config_.termination) {
    case Termination::Reversals: return by_r;
    case Termination::Trials: return by_t;
    case Termination::Either: return by_r || by_t;
    case Termination::Both: return by_r && by_t;
  }
  return false;
}

Estimate Staircase::estimate() const {
  Estimate e;
  const int n = reversals();
  int first = std::min(config_.discard_reversals, n);
  if (config_.estimate_reversals > 0) first = std::max(first, n - config_.estimate_reversals);
  e.count = n - first;
  if (e.count <= 0) { e.count = 0; return e; }
  double sum = 0, sum_levels = 0;
  for (int i = first; i < n; ++i) { sum += to_internal(reversal_levels_[i]); sum_levels += reversal_levels_[i]; }
  e.mean = from_internal(sum / e.count);
  const double mean_level = sum_levels / e.count;
  double ss = 0;
  for (int i = first; i < n; ++i) ss += (reversal_levels_[i] - mean_level) * (reversal_levels_[i] - mean_level);
  e.sd = e.count > 1 ? std::sqrt(ss / (e.count - 1)) : 0.0;
  return e;
}

double target_probability(const Rule& rule, double d, double u) {
  if (!(d > 0 && u > 0) || rule.down <= 0 || rule.up <= 0) throw std::invalid_argument("target: steps and counts must be positive");
  // P(n positives in a row before m negatives in a row), starting afresh (Feller's runs).
  const auto down_first = [&](double p) {
    const double q = 1 - p, a = std::pow(p, rule.down - 1), b = std::pow(q, rule.up - 1);
    return a * (1 - std::pow(q, rule.up)) / (a + b - a * b);
  };
  const double want = u / (u + d);  // a down-run times d balances an up-run times u
  double lo = 0.0, hi = 1.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (down_first(mid) < want ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double Staircase::target_probability() const {
  const auto final_step = [](const std::vector<double>& s, const std::vector<double>& fallback) {
    return s.empty() ? fallback.back() : s.back();
  };
  return ballistic::staircase::target_probability(config_.rule, final_step(config_.down_steps, config_.steps),
                                                  final_step(config_.up_steps, config_.steps));
}

Staircase Staircase::replay(StaircaseConfig config, const std::vector<Trial>& history) {
  Staircase s(std::move(config));
  for (std::size_t i = 0; i < history.size(); ++i) {
    // Logs written before levels were put on the grid differ from it in the last digits.
    if (std::abs(history[i].level - s.level()) > 1e-9 * std::max(1.0, std::abs(s.level())))
      throw std::invalid_argument("replay: trial " + std::to_string(i) + " was at level " + std::to_string(history[i].level) +
                                  ", the staircase would present " + std::to_string(s.level()));
    s.update(history[i].positive);
  }
  return s;
}

bool operator==(const Staircase& a, const Staircase& b) {
  return a.level_ == b.level_ && a.positives_ == b.positives_ && a.negatives_ == b.negatives_ &&
         a.last_direction_ == b.last_direction_ && a.initial_phase_ == b.initial_phase_ &&
         a.trials_at_bound_ == b.trials_at_bound_ && a.reversal_levels_ == b.reversal_levels_ && a.reversal_trials_ == b.reversal_trials_ &&
         a.history_ == b.history_ && a.config_.rule == b.config_.rule && a.config_.start == b.config_.start &&
         a.config_.steps == b.config_.steps && a.config_.down_steps == b.config_.down_steps &&
         a.config_.up_steps == b.config_.up_steps && a.config_.step_type == b.config_.step_type &&
         a.config_.min_level == b.config_.min_level && a.config_.max_level == b.config_.max_level &&
         a.config_.initial_one_up_one_down == b.config_.initial_one_up_one_down &&
         a.config_.max_reversals == b.config_.max_reversals && a.config_.max_trials == b.config_.max_trials &&
         a.config_.termination == b.config_.termination && a.config_.discard_reversals == b.config_.discard_reversals &&
         a.config_.estimate_reversals == b.config_.estimate_reversals;
}

}  // namespace ballistic::staircase
