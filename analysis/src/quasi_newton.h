// Refits near a known optimum, as a bootstrap makes them: BFGS that starts from the exact
// curvature of the original fit instead of from the identity. Internal to the analysis library.
//
// Why not Ceres' solvers: its line-search L-BFGS (GradientProblemSolver) spends most of a
// 45 us refit in its own set-up and in the 20-odd iterations an identity start needs; its
// TinySolver is Gauss-Newton, whose curvature of a binomial likelihood is off by a factor of 3.6
// along one direction at the benchmark's optimum, so it converges linearly (37 iterations). A
// bootstrap sample's optimum lies about one standard error from the original one, where the
// original curvature is close: from it, BFGS needs a handful of steps.
#pragma once

#include <Eigen/Core>

#include "likelihood_model.h"

namespace ballistic::analysis::detail {

// Search coordinates w: threshold and slope as the model's box coordinates (infinity outside
// it); lapse lambda = min + (max - min) sin^2 w2 and yes/no guess rate gamma = max sin^2 w3, so
// that a bound is reached at a finite w, where the gradient vanishes (a logit would crawl
// towards it forever); a criterion c = w3.
Eigen::Vector4d to_search(const Model& m, const double u[4]);
void natural_of_search(const Model& m, const Eigen::Vector4d& w, double natural[4]);

// The negative log-likelihood of `m` at w (search coordinates) and its gradient (0 for the
// coordinates the model holds fixed); infinity outside the model's box or where the model is
// not finite.
double value_and_gradient(const Model& m, const Eigen::Vector4d& w, Eigen::Vector4d& gradient);

// The Hessian of the negative log-likelihood at w by central differences of the gradient (the
// coordinates the model holds fixed have identity rows). Eight gradients.
Eigen::Matrix4d hessian(const Model& m, const Eigen::Vector4d& w);

// The inverse of a symmetric matrix whose eigenvalues are floored at a millionth of the largest
// magnitude: a curvature that is not positive definite (a flat direction, a bound's) still gives
// descent steps.
Eigen::Matrix4d positive_inverse(const Eigen::Matrix4d& curvature);

struct QuasiNewtonOptions {
  int max_iterations = 100;
  double function_tolerance = 1e-12;  // relative change of the negative log-likelihood
  double gradient_tolerance = 1e-9;   // max-norm of the gradient
};

struct QuasiNewtonSummary {
  bool converged = false;  // by a tolerance, not by the iteration limit or a failed search
  int iterations = 0;
  double cost = 0;         // the negative log-likelihood at the end
};

// Minimises from w (search coordinates, kept where it ends) with `inverse_curvature` as the first
// inverse Hessian (positive definite; fixed coordinates have identity rows and stay put).
// Backtracking (Armijo) line search; allocates nothing.
QuasiNewtonSummary minimise_from_curvature(const Model& m, const Eigen::Matrix4d& inverse_curvature, Eigen::Vector4d& w,
                                           const QuasiNewtonOptions& options = {});

// Refits of data sets with the levels and counts of one fitted data set (a parametric
// bootstrap's samples): each starts at the fit, with its exact curvature, found once here.
// Copying one is cheap (no heap); refit() allocates nothing.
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
  Eigen::Matrix4d inverse_curvature_;
};

}  // namespace ballistic::analysis::detail
