// The psychometric families and tasks, and their one formula: the probability of a positive
// response ("correct" in 2AFC, "error seen" in yes/no) at a level x (|E| in m/s or m/s^2).
// Templated on the number type so that Ceres' automatic differentiation runs through it;
// simulated observers call the same code with doubles.
#pragma once

#include <array>
#include <cmath>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace ballistic::core {

// cumnorm F = Phi((x - alpha) / beta); logistic F = 1 / (1 + exp(-(x - alpha) / beta));
// weibull F = 1 - exp(-(x / alpha)^beta) (x > 0); gumbel (log-Weibull, psignifit's and
// Palamedes') F = 1 - exp(-exp((x - alpha) / beta)); sdt: d'(x) = (|x| / alpha)^beta;
// sdt-linear: the paper's regression lines, d'(x) = beta + |x| / alpha (beta is the intercept).
enum class Family { CumulativeNormal, Logistic, Weibull, Gumbel, SignalDetection, SignalDetectionLinear };

// What a family is, for the code that fits, simulates and inverts it: one entry per family in
// psychometric.cpp's table, beside its formula in sigmoid() or sdt_dprime() below.
struct FamilyTraits {
  Family family;
  std::string_view name;            // as configs, the CLI and Python spell it
  bool sdt;                         // a d' function of the level (P by the task's rule), not a sigmoid F
  bool positive_levels;             // defined on levels >= 0 only: fits take alpha on a log scale
  bool positive_beta;               // beta > 0 (fits take log beta); else beta is an intercept
  bool exponent;                    // beta is an exponent: fits distrust a solution outside [0.2, 5]
  bool width;                       // beta is a width in the level's unit: its start values scale with the levels
  std::array<double, 4> beta_start_values;  // the fits' start values of beta (times the level span when `width`) ...
  int beta_start_count;                     // ... the first this many
  std::span<const double> beta_starts() const { return {beta_start_values.data(), static_cast<std::size_t>(beta_start_count)}; }
};
const FamilyTraits& traits(Family f);
const std::vector<Family>& all_families();  // in the table's order
std::string family_names();                 // "cumnorm, logistic, ... or sdt-linear", for messages and help
constexpr bool is_sdt(Family f) { return f == Family::SignalDetection || f == Family::SignalDetectionLinear; }
std::string_view family_name(Family f);   // traits(f).name
Family parse_family(std::string_view s);  // throws std::invalid_argument naming the families

// Two-interval forced choice, or yes/no with catch trials.
enum class Task { TwoInterval, YesNo };
std::string_view task_name(Task t);       // "2afc", "yesno"
Task parse_task(std::string_view s);      // throws std::invalid_argument

inline constexpr double kSqrtHalf = 0.70710678118654752440;

template <class T>
T standard_normal_cdf(const T& z) {
  using std::erfc;
  return T(0.5) * erfc(-z * T(kSqrtHalf));
}

// F(x; alpha, beta) of the sigmoid families (0 to 1, no guesses or lapses).
template <class T>
T sigmoid(Family family, const T& alpha, const T& beta, double x) {
  using std::exp;
  using std::pow;
  switch (family) {
    case Family::CumulativeNormal: return standard_normal_cdf((T(x) - alpha) / beta);
    case Family::Logistic: return T(1.0) / (T(1.0) + exp(-(T(x) - alpha) / beta));
    case Family::Gumbel: return T(1.0) - exp(-exp((T(x) - alpha) / beta));
    default: {
      using std::expm1;
      return x > 0.0 ? -expm1(-pow(T(x) / alpha, beta)) : T(0.0);  // exact where F is small, too
    }
  }
}

// {F, 1 - F} of x in one evaluation of what they share, each without cancellation.
template <class T>
std::array<T, 2> sigmoid_and_complement(Family family, const T& alpha, const T& beta, double x) {
  using std::exp;
  using std::expm1;
  using std::pow;
  switch (family) {
    case Family::CumulativeNormal: {
      // The smaller of the two by its own erfc, the larger as 1 minus it (above 0.5: no
      // cancellation), so one erfc a level.
      const T z = (T(x) - alpha) / beta;
      if (z < T(0.0)) {
        const T f = standard_normal_cdf(z);
        return {f, T(1.0) - f};
      }
      const T q = standard_normal_cdf(-z);
      return {T(1.0) - q, q};
    }
    case Family::Logistic: {
      const T z = (T(x) - alpha) / beta;
      const T e = exp(z < T(0.0) ? z : -z), near = T(1.0) / (T(1.0) + e), far = e * near;  // one exp, no overflow
      if (z < T(0.0)) return {far, near};
      return {near, far};
    }
    case Family::Gumbel: {
      const T e = exp((T(x) - alpha) / beta);
      return {T(1.0) - exp(-e), exp(-e)};
    }
    default: {
      if (!(x > 0.0)) return {T(0.0), T(1.0)};
      const T e = pow(T(x) / alpha, beta);
      return {-expm1(-e), exp(-e)};
    }
  }
}

// 1 - F(x; alpha, beta), computed without cancellation where F is close to 1.
template <class T>
T sigmoid_complement(Family family, const T& alpha, const T& beta, double x) {
  return sigmoid_and_complement(family, alpha, beta, x)[1];
}

// {psi, 1 - psi}: gamma + (1 - gamma - lambda) F and lambda + (1 - gamma - lambda) (1 - F).
template <class T>
std::array<T, 2> psychometric_and_complement(Family family, const T& alpha, const T& beta, const T& gamma, const T& lambda, double x) {
  const auto [f, q] = sigmoid_and_complement(family, alpha, beta, x);
  const T span = T(1.0) - gamma - lambda;
  return {gamma + span * f, lambda + span * q};
}

// The level x where F(x; alpha, beta) = f, for f in (0, 1). Throws std::domain_error otherwise.
double sigmoid_inverse(Family family, double alpha, double beta, double f);

// psi(x) = gamma + (1 - gamma - lambda) F(x): guess rate gamma, lapse rate lambda.
template <class T>
T psychometric(Family family, const T& alpha, const T& beta, const T& gamma, const T& lambda, double x) {
  return gamma + (T(1.0) - gamma - lambda) * sigmoid(family, alpha, beta, x);
}

// Sensitivity of a signal-detection observer: d'(x) = max(0, intercept + (|x| / alpha)^power),
// and 0 at x = 0 (an unchanged motion). A constant power of 1 skips the power function.
template <class T, class P>
T sdt_dprime(const T& alpha, const P& power, const T& intercept, double x) {
  using std::pow;
  if (x == 0.0) return T(0.0);
  const T ratio = T(std::abs(x)) / alpha;
  T d;
  if constexpr (std::is_same_v<P, double>) d = intercept + (power == 1.0 ? ratio : T(pow(ratio, power)));
  else d = intercept + pow(ratio, power);
  return d < T(0.0) ? T(0.0) : d;
}

// P(positive | d'): 2AFC Phi(d' / sqrt 2); yes/no with criterion c, Phi(d' - c). A lapse (rate
// `lapse`) answers at random instead. `negative`: P(negative | d') instead, without cancellation.
template <class T>
T sdt_probability(Task task, const T& dprime, const T& criterion, const T& lapse, bool negative = false) {
  const T z = task == Task::TwoInterval ? dprime * T(kSqrtHalf) : dprime - criterion;
  return lapse * T(0.5) + (T(1.0) - lapse) * standard_normal_cdf(negative ? -z : z);
}

// P(positive | x) in the parameters a fit estimates: (alpha, beta, lambda, fourth), where the
// fourth is the criterion c for the sdt families in yes/no and the guess rate gamma otherwise
// (2AFC: always 0.5).
template <class T>
T probability(Family family, Task task, const T& alpha, const T& beta, const T& lambda, const T& fourth, double x) {
  if (family == Family::SignalDetection) return sdt_probability(task, sdt_dprime(alpha, beta, T(0.0), x), fourth, lambda);
  if (family == Family::SignalDetectionLinear) return sdt_probability(task, sdt_dprime(alpha, 1.0, beta, x), fourth, lambda);
  const T gamma = task == Task::TwoInterval ? T(0.5) : fourth;
  return psychometric(family, alpha, beta, gamma, lambda, x);
}

// {probability(...), 1 - probability(...)} in one evaluation, each without cancellation.
template <class T>
std::array<T, 2> probability_and_complement(Family family, Task task, const T& alpha, const T& beta, const T& lambda, const T& fourth,
                                            double x) {
  if (is_sdt(family)) {
    const T d = family == Family::SignalDetection ? sdt_dprime(alpha, beta, T(0.0), x) : sdt_dprime(alpha, 1.0, beta, x);
    return {sdt_probability(task, d, fourth, lambda), sdt_probability(task, d, fourth, lambda, true)};
  }
  const T gamma = task == Task::TwoInterval ? T(0.5) : fourth;
  return psychometric_and_complement(family, alpha, beta, gamma, lambda, x);
}

// 1 - probability(...), computed without cancellation: lambda + (1 - gamma - lambda) (1 - F), or
// P(negative | d').
template <class T>
T probability_complement(Family family, Task task, const T& alpha, const T& beta, const T& lambda, const T& fourth, double x) {
  return probability_and_complement(family, task, alpha, beta, lambda, fourth, x)[1];
}

}  // namespace ballistic::core
