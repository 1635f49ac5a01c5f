#include "ballistic/staircase/observer.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <map>
#include <numbers>
#include <stdexcept>

#include "ballistic/staircase/interleave.h"

namespace ballistic::staircase {

double normal_cdf(double z) { return 0.5 * std::erfc(-z / std::numbers::sqrt2); }

double normal_quantile(double p) {
  if (!(p > 0.0 && p < 1.0)) throw std::domain_error("normal_quantile: p must lie in (0, 1)");
  // Acklam's rational approximation, then two Halley steps on Phi(x) - p.
  static const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02, -2.759285104469687e+02,
                             1.383577518672690e+02, -3.066479806614716e+01, 2.506628277459239e+00};
  static const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                             6.680131188771972e+01, -1.328068155288572e+01};
  static const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                             -2.549732539343734e+00, 4.374664141464968e+00, 2.938163982698783e+00};
  static const double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                             3.754408661907416e+00};
  const double low = 0.02425;
  double x;
  if (p < low) {
    const double q = std::sqrt(-2 * std::log(p));
    x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) / ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  } else if (p <= 1 - low) {
    const double q = p - 0.5, r = q * q;
    x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
        (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
  } else {
    const double q = std::sqrt(-2 * std::log(1 - p));
    x = -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) / ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  }
  for (int i = 0; i < 2; ++i) {
    const double e = normal_cdf(x) - p;
    const double u = e * std::sqrt(2 * std::numbers::pi) * std::exp(0.5 * x * x);
    x -= u / (1 + 0.5 * x * u);
  }
  return x;
}

std::string_view family_name(Family f) {
  switch (f) {
    case Family::CumulativeNormal: return "cumnorm";
    case Family::Logistic: return "logistic";
    case Family::Weibull: return "weibull";
  }
  return "?";
}

Family parse_family(std::string_view s) {
  for (Family f : {Family::CumulativeNormal, Family::Logistic, Family::Weibull})
    if (family_name(f) == s) return f;
  throw std::invalid_argument("family '" + std::string(s) + "' is not cumnorm, logistic or weibull");
}

double PsychometricFunction::core(double x) const {
  switch (family) {
    case Family::CumulativeNormal: return normal_cdf((x - alpha) / beta);
    case Family::Logistic: return 1.0 / (1.0 + std::exp(-(x - alpha) / beta));
    case Family::Weibull: return x > 0 ? 1.0 - std::exp(-std::pow(x / alpha, beta)) : 0.0;
  }
  return 0.0;
}

double PsychometricFunction::operator()(double x) const { return gamma + (1.0 - gamma - lambda) * core(x); }

double SignalDetection::dprime(double level) const {
  return std::max(0.0, intercept + std::pow(std::abs(level) / alpha, beta));
}

double SignalDetection::positive_probability(double level) const {
  const double d = level == 0.0 ? 0.0 : dprime(level);
  const double p = task == Task::TwoInterval ? normal_cdf(d / std::numbers::sqrt2) : normal_cdf(d - criterion);
  return 0.5 * lapse + (1.0 - lapse) * p;
}

double SignalDetection::false_alarm_rate() const { return 0.5 * lapse + (1.0 - lapse) * normal_cdf(-criterion); }

double Observer::probability(double level) const {
  return kind_ == Kind::Psychometric ? psi_(level) : sdt_.positive_probability(level);
}

Response Observer::respond(double level, std::mt19937_64& rng) const {
  if (kind_ == Kind::Psychometric) return {uniform_unit(rng) < psi_(level), -1};
  const SignalDetection& s = sdt_;
  if (s.lapse > 0 && uniform_unit(rng) < s.lapse) {
    const bool positive = uniform_unit(rng) < 0.5;
    return {positive, s.rating_criteria.empty() ? -1 : static_cast<int>(uniform_below(rng, 10))};
  }
  const double d = level == 0.0 ? 0.0 : s.dprime(level);
  if (s.task == Task::TwoInterval) return {uniform_unit(rng) < normal_cdf(d / std::numbers::sqrt2), -1};
  // Yes/no: evidence ~ N(d', 1); "error" above the criterion; ratings from the ordered criteria
  // (0: most confident there is an error).
  const double u = std::clamp(uniform_unit(rng), 1e-16, 1.0 - 1e-16);
  const double evidence = d + normal_quantile(u);
  Response r{evidence > s.criterion, -1};
  if (!s.rating_criteria.empty()) {
    int above = 0;
    for (double c : s.rating_criteria) above += evidence > c;
    r.rating = static_cast<int>(s.rating_criteria.size()) - above;
  }
  return r;
}

double Observer::level_for(double p, double lo, double hi) const {
  double flo = probability(lo) - p, fhi = probability(hi) - p;
  if (flo * fhi > 0) throw std::domain_error("level_for: probability " + std::to_string(p) + " is not reached in the range");
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    const double fm = probability(mid) - p;
    if ((fm < 0) == (flo < 0)) { lo = mid; flo = fm; } else { hi = mid; }
  }
  return 0.5 * (lo + hi);
}

std::string_view condition_name(PaperCondition c) {
  switch (c) {
    case PaperCondition::HorizontalAcceleration: return "H_accel";
    case PaperCondition::HorizontalDeceleration: return "H_decel";
    case PaperCondition::VerticalAcceleration: return "V_accel";
    case PaperCondition::VerticalDeceleration: return "V_decel";
    case PaperCondition::GravityDecreased: return "G_decr";
    case PaperCondition::GravityIncreased: return "G_incr";
  }
  return "?";
}

PaperCondition parse_condition(std::string_view s) {
  for (int i = 0; i < 6; ++i)
    if (condition_name(static_cast<PaperCondition>(i)) == s) return static_cast<PaperCondition>(i);
  throw std::invalid_argument("condition '" + std::string(s) + "' is not H_accel, H_decel, V_accel, V_decel, G_decr or G_incr");
}

RegressionLine table1_line(PaperCondition c) {
  // Reitsma & Pollard (2003), Table 1, last column.
  static const RegressionLine lines[] = {{0.00, 2.44}, {0.05, 1.52}, {-0.25, 2.32}, {0.00, 0.81}, {-0.12, 0.48}, {-0.05, 0.10}};
  return lines[static_cast<int>(c)];
}

SignalDetection paper_observer(PaperCondition c, Task task, double spread, double z) {
  const RegressionLine line = table1_line(c);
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
  double v = 0;
  const std::string& t = it->second;
  auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  if (ec != std::errc() || end != t.data() + t.size() || !std::isfinite(v))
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
  if (kind == "cumnorm" || kind == "logistic" || kind == "weibull") {
    PsychometricFunction f;
    f.family = parse_family(kind);
    f.alpha = number(spec, params, "alpha", 0, true);
    f.beta = number(spec, params, "beta", 0, true);
    f.gamma = number(spec, params, "gamma", 0.0);
    f.lambda = number(spec, params, "lambda", 0.0);
    no_leftovers(spec, params);
    check(spec, f.beta > 0, "beta must be positive");
    check(spec, f.family != Family::Weibull || f.alpha > 0, "weibull alpha must be positive");
    check(spec, f.gamma >= 0 && f.lambda >= 0 && f.gamma + f.lambda < 1, "need gamma, lambda >= 0 and gamma + lambda < 1");
    return Observer(f);
  }
  if (kind == "sdt2afc" || kind == "sdtyn" || kind == "paper" || kind == "paper2afc") {
    SignalDetection s;
    s.task = (kind == "sdt2afc" || kind == "paper2afc") ? Task::TwoInterval : Task::YesNo;
    if (kind.starts_with("paper")) {
      auto it = params.find("condition");
      check(spec, it != params.end(), "needs condition=H_accel (or H_decel, V_accel, V_decel, G_decr, G_incr)");
      const PaperCondition c = parse_condition(it->second);
      params.erase(it);
      const double spread = number(spec, params, "spread", 0.0), z = number(spec, params, "z", 0.0);
      s = paper_observer(c, s.task, spread, z);
    } else {
      s.alpha = number(spec, params, "alpha", 0, true);
      s.beta = number(spec, params, "beta", 1.0);
      s.intercept = number(spec, params, "intercept", 0.0);
    }
    s.criterion = number(spec, params, "c", s.task == Task::YesNo ? 1.0 : 0.0);
    s.lapse = number(spec, params, "lapse", 0.0);
    no_leftovers(spec, params);
    check(spec, s.alpha > 0 && s.beta > 0, "alpha and beta must be positive");
    check(spec, s.lapse >= 0 && s.lapse < 1, "lapse must lie in [0, 1)");
    return Observer(s);
  }
  throw std::invalid_argument("observer '" + std::string(spec) +
                              "': kind must be cumnorm, logistic, weibull, sdt2afc, sdtyn, paper or paper2afc");
}

}  // namespace ballistic::staircase
