// Parametric bootstrap of a fit: intervals for parameters and thresholds, goodness of fit, and
// the likelihood-ratio test of two conditions sharing one psychometric function.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "ballistic/analysis/fit.h"

namespace ballistic::analysis {

struct BootstrapOptions {
  int samples = 1000;
  std::uint64_t seed = 1;   // sample i draws from its own generator: results do not depend on threads
  int threads = 2;
  double level = 0.95;      // of the intervals
  Target target;            // for the threshold interval
};

using Interval = std::array<double, 2>;  // [low, high]

struct BootstrapResult {
  double threshold = 0;          // of the original fit
  Interval threshold_ci{}, alpha_ci{}, beta_ci{}, lambda_ci{};
  double deviance_p = 1;         // P(bootstrap deviance >= observed): goodness of fit
  int samples = 0, used = 0;     // refits that converged and reached the target
  // Each sample's refitted threshold in sample order, NaN where the refit failed: sample i of two
  // bootstraps pairs them (a ratio's interval, say).
  std::vector<double> threshold_samples;
};

// The central `level` interval of the finite values among `values` (linear interpolation between
// order statistics); NaN ends when fewer than 10 are finite.
Interval percentile_interval(std::vector<double> values, double level = 0.95);

// Simulates `samples` data sets from the fitted function at the data's levels and counts,
// refits each, and takes percentile intervals. Throws std::invalid_argument for samples < 10.
BootstrapResult bootstrap(const Data& data, const FitOptions& options, const FitResult& fitted, const BootstrapOptions& b);

struct ComparisonOptions {
  int samples = 200;         // Monte Carlo samples under the shared model
  std::uint64_t seed = 1;
  int threads = 2;
};

struct ComparisonResult {
  double lr = 0;             // 2 (loglik separate - loglik shared) >= 0
  int df = 0;                // parameters freed by separate fits
  double p_asymptotic = 1;   // chi-squared(df)
  double p_monte_carlo = 1;  // (1 + #{LR* >= LR}) / (1 + samples)
  FitResult shared, a, b;
};

// Likelihood-ratio test of "both conditions share threshold and slope (one function)" against
// "each has its own" (human vs sphere, say).
ComparisonResult compare_conditions(const Data& a, const Data& b, const FitOptions& options, const ComparisonOptions& c);

// Two-sided sign-flip (permutation) test that paired differences `d` have mean zero: the share
// of the 2^n sign patterns whose |mean| reaches the observed one. Exact up to n = 20; beyond, 2^20
// patterns drawn from `seed`. NaNs are left out; fewer than 2 differences give 1.
double sign_flip_p(const std::vector<double>& d, std::uint64_t seed = 1);

// Survival function of the chi-squared distribution with df degrees of freedom.
double chi_squared_sf(double x, int df);

}  // namespace ballistic::analysis
