// Psychometric functions for fitting: P(positive response | level) for each family and task.
// Templated on the number type so Ceres' automatic differentiation can run through them.
#pragma once

#include <cmath>
#include <string_view>

namespace ballistic::analysis {

// cumnorm F = Phi((x - alpha) / beta); logistic F = 1 / (1 + exp(-(x - alpha) / beta));
// weibull F = 1 - exp(-(x / alpha)^beta) (x > 0); sdt: d'(x) = (|x| / alpha)^beta mapped to
// P(correct) = Phi(d' / sqrt 2) (2AFC) or P(yes) = Phi(d' - c) (yes/no); sdt-linear: the paper's
// regression lines, d'(x) = max(0, beta + |x| / alpha) (beta is the intercept), mapped alike.
enum class Family { CumulativeNormal, Logistic, Weibull, SignalDetection, SignalDetectionLinear };
constexpr bool is_sdt(Family f) { return f == Family::SignalDetection || f == Family::SignalDetectionLinear; }
enum class Task { TwoInterval, YesNo };

std::string_view family_name(Family f);   // "cumnorm", "logistic", "weibull", "sdt"
Family parse_family(std::string_view s);  // throws std::invalid_argument
std::string_view task_name(Task t);       // "2afc", "yesno"
Task parse_task(std::string_view s);

// Natural parameters. gamma is the guess rate (0.5 for 2AFC; the false-alarm rate for yes/no,
// for the sdt family gamma = Phi(-c)); lambda the lapse rate.
struct Parameters {
  double alpha = 0, beta = 1, lambda = 0, gamma = 0.5;
};

template <class T>
T standard_normal_cdf(const T& z) {
  using std::erfc;
  return T(0.5) * erfc(-z * T(0.70710678118654752440));
}

// P(positive | x) for parameters (alpha, beta, lambda, gamma-or-criterion). For the sdt family
// in yes/no, the fourth parameter is the criterion c; otherwise it is gamma.
template <class T>
T probability(Family family, Task task, const T& alpha, const T& beta, const T& lambda, const T& fourth, double x) {
  using std::exp;
  using std::pow;
  if (is_sdt(family)) {
    T d = x == 0.0 ? T(0.0) : family == Family::SignalDetection ? pow(T(std::abs(x)) / alpha, beta) : beta + T(std::abs(x)) / alpha;
    if (d < T(0.0)) d = T(0.0);
    const T core = task == Task::TwoInterval ? standard_normal_cdf(d * T(0.70710678118654752440))
                                             : standard_normal_cdf(d - fourth);
    return lambda * T(0.5) + (T(1.0) - lambda) * core;
  }
  T f;
  switch (family) {
    case Family::CumulativeNormal: f = standard_normal_cdf((T(x) - alpha) / beta); break;
    case Family::Logistic: f = T(1.0) / (T(1.0) + exp(-(T(x) - alpha) / beta)); break;
    default: f = x > 0.0 ? T(1.0) - exp(-pow(T(x) / alpha, beta)) : T(0.0); break;
  }
  const T gamma = task == Task::TwoInterval ? T(0.5) : fourth;
  return gamma + (T(1.0) - gamma - lambda) * f;
}

}  // namespace ballistic::analysis
