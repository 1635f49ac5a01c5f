// The negative log-likelihood with its exact gradient and Hessian, and Newton's method on it: the
// cold fits' minimiser. Internal to the analysis library.
//
// Per level the probability depends on the threshold and slope only through one location z (the
// sigmoid's argument, the log of d', or d' itself), and on the lapse and the guess rate or
// criterion directly; each family's F, F' and F'' are closed forms. So the Hessian costs little
// more than the gradient, and Newton's method converges in a few steps where a gradient method
// needs twenty or more (measured on the benchmark's data: 6 steps against L-BFGS's 24).
#pragma once

#include <limits>

#include <Eigen/Core>

#include "likelihood_model.h"

namespace ballistic::analysis::detail {

// Search coordinates w: threshold and slope as the model's box coordinates (infinity outside
// it); lapse lambda = min + (max - min) sin^2 w2 and yes/no guess rate gamma = max sin^2 w3, so
// that a bound is reached at a finite w, where the gradient vanishes (a logit would crawl
// towards it forever); a criterion c = w3.
Eigen::Vector4d to_search(const Model& m, const double u[4]);
void natural_of_search(const Model& m, const Eigen::Vector4d& w, double natural[4]);

// The negative log-likelihood of `m` at w (search coordinates): infinity outside the model's box
// or where it is not finite.
double cost_at(const Model& m, const Eigen::Vector4d& w);

// The same with its gradient and Hessian in w. The coordinates the model holds fixed have a zero
// gradient and identity rows.
double cost_with_derivatives(const Model& m, const Eigen::Vector4d& w, Eigen::Vector4d& gradient, Eigen::Matrix4d& hessian);

struct NewtonOptions {
  int max_iterations = 500;
  double function_tolerance = 1e-14;  // relative: the Newton decrement or a step's decrease
  double gradient_tolerance = 1e-9;   // max-norm of the gradient
  // After this many steps, a step's relative decrease below crawl_tolerance is convergence too.
  int crawl_after = 8;
  double crawl_tolerance = 1e-11;
};

struct NewtonSummary {
  bool converged = false;  // by a tolerance, not by the iteration limit or a failed search
  int iterations = 0;
  double cost = 0;          // the negative log-likelihood at the end
  Eigen::Matrix4d hessian = Eigen::Matrix4d::Constant(std::numeric_limits<double>::quiet_NaN());  // in w, at the end
};

// Minimises from w (kept where it ends) by Newton steps, each damped towards steepest descent
// until the Hessian is positive definite, with a backtracking (Armijo) line search. Allocates
// nothing.
NewtonSummary minimise_newton(const Model& m, Eigen::Vector4d& w, const NewtonOptions& options = {});

// d natural_i / d w_i at w: the scale from search to natural coordinates, per coordinate (alpha,
// beta, lambda, fourth), 0 for fixed ones.
Eigen::Vector4d natural_scale(const Model& m, const Eigen::Vector4d& w);

}  // namespace ballistic::analysis::detail
