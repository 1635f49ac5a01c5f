#include "ballistic/core/numbers.h"
#include "ballistic/staircase/observer.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <map>
#include <stdexcept>

#include "ballistic/core/normal.h"
#include "ballistic/core/random.h"

namespace ballistic::staircase {

double PsychometricFunction::core(double x) const { return core::sigmoid(family, alpha, beta, x); }

double PsychometricFunction::operator()(double x) const { return core::psychometric(family, alpha, beta, gamma, lambda, x); }

double SignalDetection::dprime(double level) const { return core::sdt_dprime(alpha, beta, intercept, level); }

double SignalDetection::positive_probability(double level) const {
  return core::sdt_probability(task, dprime(level), criterion, lapse);
}

double SignalDetection::false_alarm_rate() const { return core::sdt_probability(core::Task::YesNo, 0.0, criterion, lapse); }

double Observer::probability(double level) const {
  return kind_ == Kind::Psychometric ? psi_(level) : sdt_.positive_probability(level);
}

Response Observer::respond(double level, std::mt19937_64& rng) const {
  if (kind_ == Kind::Psychometric) return {core::uniform_unit(rng) < psi_(level), -1};
  const SignalDetection& s = sdt_;
  if (s.lapse > 0 && core::uniform_unit(rng) < s.lapse) {
    const bool positive = core::uniform_unit(rng) < 0.5;
    return {positive, s.rating_criteria.empty() ? -1 : static_cast<int>(core::uniform_below(rng, 10))};
  }
  const double d = s.dprime(level);
  if (s.task == core::Task::TwoInterval) return {core::uniform_unit(rng) < core::sdt_probability(s.task, d, 0.0, 0.0), -1};
  // Yes/no: evidence ~ N(d', 1); "error" above the criterion; ratings from the ordered criteria
  // (0: most confident there is an error).
  const double u = std::clamp(core::uniform_unit(rng), 1e-16, 1.0 - 1e-16);
  const double evidence = d + core::normal_quantile(u);
  Response r{evidence > s.criterion, -1};
  if (!s.rating_criteria.empty()) {
    int above = 0;
    for (double c : s.rating_criteria) above += evidence > c;
    r.rating = static_cast<int>(s.rating_criteria.size()) - above;
  }
  return r;
}

double Observer::level_for(double p, double lo, double hi) const {
  if (kind_ == Kind::SignalDetection) lo = std::max(lo, 0.0);  // d' is of |E|: the levels are magnitudes
  if (!(lo <= hi)) throw std::domain_error("level_for: the range holds no level" + std::string(kind_ == Kind::SignalDetection ? " of 0 or more" : ""));
  double flo = probability(lo) - p, fhi = probability(hi) - p;
  if (flo * fhi > 0) throw std::domain_error("level_for: probability " + std::to_string(p) + " is not reached in the range");
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    const double fm = probability(mid) - p;
    if ((fm < 0) == (flo < 0)) { lo = mid; flo = fm; } else { hi = mid; }
  }
  return 0.5 * (lo + hi);
}

SignalDetection paper_observer(core::PaperCondition c, core::Task task, double spread, double z) {
  const core::RegressionLine line = core::table1_line(c);
  SignalDetection s;
  s.task = task;
  s.alpha = 1.0 / (line.slope * std::exp(spread * z));
  s.beta = 1.0;
  s.intercept = line.intercept;
  return s;
}

namespace {

std::map<std::string, std::string> parse_params(std::string_view spec, std::string_view body) {
  std::map<std::string, std::string> out;
  std::size_t start = 0;
  while (start < body.size()) {
    std::size_t end = body.find(',', start);
    if (end == std::string_view::npos) end = body.size();
    const std::string_view item = body.substr(start, end - start);
    const std::size_t eq = item.find('=');
    if (eq == std::string_view::npos || eq == 0)
      throw std::invalid_argument("observer '" + std::string(spec) + "': '" + std::string(item) + "' is not name=value");
    out[std::string(item.substr(0, eq))] = std::string(item.substr(eq + 1));
    start = end + 1;
  }
  return out;
}

double number(std::string_view spec, std::map<std::string, std::string>& params, const std::string& name, double fallback,
              bool required = false) {
  auto it = params.find(name);
  if (it == params.end()) {
    if (required) throw std::invalid_argument("observer '" + std::string(spec) + "' needs " + name);
    return fallback;
  }
  const std::string& t = it->second;
  const std::optional<double> read = core::parse_double(t);
  const double v = read.value_or(0.0);
  if (!read || !std::isfinite(v))
    throw std::invalid_argument("observer '" + std::string(spec) + "': " + name + "=" + t + " is not a number");
  params.erase(it);
  return v;
}

void no_leftovers(std::string_view spec, const std::map<std::string, std::string>& params) {
  if (!params.empty())
    throw std::invalid_argument("observer '" + std::string(spec) + "': unknown parameter '" + params.begin()->first + "'");
}

void check(std::string_view spec, bool ok, const std::string& why) {
  if (!ok) throw std::invalid_argument("observer '" + std::string(spec) + "': " + why);
}

}  // namespace

Observer parse_observer(std::string_view spec) {
  const std::size_t colon = spec.find(':');
  const std::string kind(spec.substr(0, colon));
  auto params = parse_params(spec, colon == std::string_view::npos ? std::string_view() : spec.substr(colon + 1));
  const auto sigmoid = [](std::string_view name) {
    try {
      return !core::traits(core::parse_family(name)).sdt;
    } catch (const std::invalid_argument&) {
      return false;
    }
  };
  if (sigmoid(kind)) {
    PsychometricFunction f;
    f.family = core::parse_family(kind);
    f.alpha = number(spec, params, "alpha", 0, true);
    f.beta = number(spec, params, "beta", 0, true);
    f.gamma = number(spec, params, "gamma", 0.0);
    f.lambda = number(spec, params, "lambda", 0.0);
    no_leftovers(spec, params);
    check(spec, f.beta > 0, "beta must be positive");
    check(spec, !core::traits(f.family).positive_levels || f.alpha > 0, kind + " alpha must be positive");
    check(spec, f.gamma >= 0 && f.lambda >= 0 && f.gamma + f.lambda < 1, "need gamma, lambda >= 0 and gamma + lambda < 1");
    return Observer(f);
  }
  if (kind == "sdt2afc" || kind == "sdtyn" || kind == "paper" || kind == "paper2afc") {
    SignalDetection s;
    s.task = (kind == "sdt2afc" || kind == "paper2afc") ? core::Task::TwoInterval : core::Task::YesNo;
    if (kind.starts_with("paper")) {
      auto it = params.find("condition");
      check(spec, it != params.end(), "needs condition=H_accel (or H_decel, V_accel, V_decel, G_decr, G_incr)");
      const core::PaperCondition c = core::parse_condition(it->second);
      params.erase(it);
      const double spread = number(spec, params, "spread", 0.0), z = number(spec, params, "z", 0.0);
      s = paper_observer(c, s.task, spread, z);
    } else {
      s.alpha = number(spec, params, "alpha", 0, true);
      s.beta = number(spec, params, "beta", 1.0);
      s.intercept = number(spec, params, "intercept", 0.0);
    }
    s.criterion = number(spec, params, "c", s.task == core::Task::YesNo ? 1.0 : 0.0);
    s.lapse = number(spec, params, "lapse", 0.0);
    no_leftovers(spec, params);
    check(spec, s.alpha > 0 && s.beta > 0, "alpha and beta must be positive");
    check(spec, s.lapse >= 0 && s.lapse < 1, "lapse must lie in [0, 1)");
    return Observer(s);
  }
  throw std::invalid_argument("observer '" + std::string(spec) +
                              "': kind must be a family (" + core::family_names() + ") or sdt2afc, sdtyn, paper or paper2afc");
}

}  // namespace ballistic::staircase
