// Refits near a known optimum, as a bootstrap makes them. Internal to the analysis library.
//
// Why not Ceres' solvers: its line-search L-BFGS (GradientProblemSolver) spends most of a
// 45 us refit in its own set-up and in the 20-odd iterations an identity start needs; its
// TinySolver is Gauss-Newton, whose curvature of a binomial likelihood is off by a factor of 3.6
// along one direction at the benchmark's optimum, so it converges linearly (37 iterations).
// Newton's method on the exact Hessian needs a handful of steps.
#pragma once

#include <Eigen/Core>

#include "likelihood_model.h"

namespace ballistic::analysis::detail {

// Refits of data sets with the levels and counts of one fitted data set (a parametric
// bootstrap's samples): Newton's method (newton.h) from the fit, whose minimum lies about a
// standard error away, in a handful of steps. Copying one is cheap (no heap); refit() allocates
// nothing.
class Refitter {
 public:
  // Throws std::invalid_argument as fit() does for data that cannot be fitted.
  Refitter(const Data& data, const FitOptions& options, const FitResult& fitted);
  // The maximum-likelihood fit of `sample` (same levels as the data given above); converged =
  // false when the search stopped short.
  FitResult refit(const Data& sample) const;

 private:
  FitOptions options_;  // with the fit's family
  LevelRange range_;
  // A function that rises within two gaps between levels has a likelihood with a minimum for each
  // gap its step may sit in, and the one nearest the original fit is not always a sample's
  // lowest: each refit then searches from the sample's grid start too (measured on 1000 data
  // sets: without it, the 2AFC intervals covered 27 fewer thresholds than the line search's).
  bool steep_ = false;
  Eigen::Vector4d start_;
};

}  // namespace ballistic::analysis::detail
