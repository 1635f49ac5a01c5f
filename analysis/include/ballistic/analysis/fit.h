// Maximum-likelihood fits of psychometric functions, and their thresholds.
//
//   Data d = Data::grouped({0.05, 0.1, 0.2}, {12, 15, 19}, {20, 20, 20});
//   FitOptions o;  o.task = Task::TwoInterval;
//   FitResult r = fit(d, o);
//   double t = threshold(r, Target::dprime(0.25));
#pragma once

#include <string>
#include <vector>

#include "ballistic/core/constants.h"
#include "ballistic/core/psychometric.h"

namespace ballistic::analysis {

// Natural parameters. gamma is the guess rate (0.5 for 2AFC; the false-alarm rate for yes/no,
// for the sdt families gamma = Phi(-c)); lambda the lapse rate.
struct Parameters {
  double alpha = 0, beta = 1, lambda = 0, gamma = 0.5;
};

// Responses grouped by level: k positive of n at each level. Levels are distinct.
struct Data {
  std::vector<double> level, k, n;
  // Throws std::invalid_argument naming the row for negative or non-finite counts, k > n,
  // n = 0 rows, or mismatched lengths; merges repeated levels (equal within 1e-9, relative).
  static Data grouped(std::vector<double> level, std::vector<double> k, std::vector<double> n);
  // Trial-level data: one (level, response) per trial, response 0 or 1.
  static Data trials(const std::vector<double>& level, const std::vector<int>& response);
  double total() const;
};

struct FitOptions {
  core::Family family = core::Family::CumulativeNormal;
  core::Task task = core::Task::TwoInterval;
  // Lapse rate: free within [lambda_min, lambda_max], or fixed when they are equal.
  double lambda_min = 0.0, lambda_max = 0.06;
  // Yes/no guess rate (false alarms): free in [0, gamma_max] unless fixed (>= 0), e.g. from
  // catch trials. 2AFC always uses 0.5.
  double fixed_gamma = -1.0, gamma_max = 0.5;
};

struct FitResult {
  Parameters params;
  Parameters se;                  // standard errors from the observed information; 0 for fixed ones
  core::Family family = core::Family::CumulativeNormal;
  core::Task task = core::Task::TwoInterval;
  double criterion = 0;           // sdt yes/no only: c, with gamma = Phi(-c)
  double loglik = 0;              // binomial log-likelihood, coefficients included
  double deviance = 0;            // against the saturated model
  bool converged = false;
  std::string message;            // why not, when not
  // P(positive | x) under the fitted parameters.
  double probability(double x) const;
};

// Fits by maximum likelihood: Newton's method on the likelihood's exact derivatives, from a
// straight line through the data's response rates on the family's scale, in coordinates where
// every bound is reached at a finite point. A result that may be a poor minimum of a likelihood
// with several (a step function, a rate at its bound, a poor fit...) is searched again from a
// grid of starts and by Ceres' gradient solver (L-BFGS), and the lowest minimum is kept. Throws
// std::invalid_argument for data that cannot be fitted (no rows, one level, weibull/sdt with
// non-positive levels); returns converged = false with a message when the solver does not
// converge. Never returns NaN parameters. About 4.4 us for 7 levels (bench_analysis).
FitResult fit(const Data& data, const FitOptions& options = {});

// Whether a fit's slope (beta) lies at an edge of the range fits search (within 1e-3 of it in the
// fit's coordinates): the data did not pin it down, and the threshold may be an artefact.
bool slope_at_bound(const Data& data, const FitOptions& options, const FitResult& r);

struct Target;
// The converged fit of highest likelihood among `families` (each fitted with `options`
// otherwise; the result's family says which). Every family here has the same free parameters
// (location, scale, guess or criterion, lapse), so this is also the choice by AIC. Families
// that cannot be fitted, do not converge or (given `reaching`) never reach that target are
// passed over; throws std::invalid_argument when none is left.
FitResult fit_best(const Data& data, FitOptions options, const std::vector<core::Family>& families,
                   const Target* reaching = nullptr);

// A refit starting from an earlier fit (a bootstrap sample, say): Newton's method from the
// earlier fit's parameters, which reaches a nearby optimum in a handful of steps (and, where the
// earlier function is a step, from the sample's grid start too); no standard errors unless asked
// for. The earlier fit's family is used.
FitResult refit(const Data& data, const FitOptions& options, const FitResult& start, bool standard_errors = false);

// What a threshold is the level of: a probability of a positive response (lapses and guesses
// included), or a sensitivity d' (2AFC: Pc = Phi(d'/sqrt 2); yes/no: H = Phi(d' + z(gamma))),
// which is read off the function without lapses.
struct Target {
  enum class Kind { Probability, Dprime } kind = Kind::Dprime;
  double value = core::kPaperTargetDprime;
  static Target probability(double p) { return {Kind::Probability, p}; }
  static Target dprime(double d) { return {Kind::Dprime, d}; }
};

// The level at which the fitted function reaches the target. Throws std::domain_error if it
// never does (e.g. a probability above 1 - lambda).
double threshold(const FitResult& fit, const Target& target);

}  // namespace ballistic::analysis
