#include "quasi_newton.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>
#include <ceres/jet.h>


namespace ballistic::analysis::detail {
namespace {

// Which coordinates the model lets move: threshold, slope, then lapse and fourth if free.
Eigen::Vector4d free_mask(const Model& m) { return {1.0, 1.0, m.lambda_free ? 1.0 : 0.0, m.fourth_free ? 1.0 : 0.0}; }

template <class T>
bool natural_at(const Model& m, const T* w, T& alpha, T& beta, T& lambda, T& fourth) {
  using std::exp;
  using std::sin;
  for (int i = 0; i < 2; ++i)
    if (w[i] < T(m.u_lo[i]) || w[i] > T(m.u_hi[i])) return false;
  alpha = m.log_alpha() ? exp(w[0]) : w[0];
  beta = m.log_beta() ? exp(w[1]) : w[1];
  const T s2 = sin(w[2]), s3 = sin(w[3]);
  lambda = m.lambda_free ? T(m.lmin) + T(m.lmax - m.lmin) * s2 * s2 : T(m.lmin);
  if (!m.fourth_free) fourth = T(m.fourth_fixed);
  else if (m.sdt_yes_no()) fourth = w[3];
  else fourth = T(m.gmax) * s3 * s3;
  return true;
}

}  // namespace

Eigen::Vector4d to_search(const Model& m, const double u[4]) {
  double a, b, l, f;
  m.natural(u, a, b, l, f);
  const auto angle = [](double share) { return std::asin(std::sqrt(std::clamp(share, 1e-4, 1 - 1e-4))); };
  Eigen::Vector4d w(u[0], u[1], 0, 0);
  if (m.lambda_free) w[2] = angle((l - m.lmin) / (m.lmax - m.lmin));
  if (m.fourth_free) w[3] = m.sdt_yes_no() ? f : angle(f / m.gmax);
  return w;
}

void natural_of_search(const Model& m, const Eigen::Vector4d& w, double natural[4]) {
  (void)natural_at(m, w.data(), natural[0], natural[1], natural[2], natural[3]);
}

double value_and_gradient(const Model& m, const Eigen::Vector4d& w, Eigen::Vector4d& gradient) {
  using Jet = ceres::Jet<double, 4>;
  const Jet x[4] = {Jet(w[0], 0), Jet(w[1], 1), Jet(w[2], 2), Jet(w[3], 3)};
  Jet a, b, l, f;
  if (!natural_at(m, x, a, b, l, f)) return std::numeric_limits<double>::infinity();
  const Jet cost = m.nll_natural(a, b, l, f);
  if (!Model::finite(cost)) return std::numeric_limits<double>::infinity();
  gradient = cost.v.cwiseProduct(free_mask(m));
  return cost.a;
}

Eigen::Matrix4d hessian(const Model& m, const Eigen::Vector4d& w) {
  const Eigen::Vector4d mask = free_mask(m);
  Eigen::Matrix4d h = Eigen::Matrix4d::Identity();
  for (int i = 0; i < 4; ++i) {
    if (mask[i] == 0) continue;
    const double step = 1e-5 * std::max(1.0, std::abs(w[i]));
    Eigen::Vector4d up = w, down = w, g_up, g_down;
    up[i] += step;
    down[i] -= step;
    if (!std::isfinite(value_and_gradient(m, up, g_up)) || !std::isfinite(value_and_gradient(m, down, g_down))) continue;
    h.col(i) = (g_up - g_down) / (2 * step);
  }
  return 0.5 * (h + h.transpose());  // fixed rows are 0 already: the gradient leaves them out
}

Eigen::Matrix4d positive_inverse(const Eigen::Matrix4d& curvature) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eigen(curvature);
  const double largest = std::max(eigen.eigenvalues().cwiseAbs().maxCoeff(), 1e-12);
  const Eigen::Vector4d floored_inverse = eigen.eigenvalues().cwiseMax(1e-6 * largest).cwiseInverse();
  return eigen.eigenvectors() * floored_inverse.asDiagonal() * eigen.eigenvectors().transpose();
}

QuasiNewtonSummary minimise_from_curvature(const Model& m, const Eigen::Matrix4d& inverse_curvature, Eigen::Vector4d& w,
                                           const QuasiNewtonOptions& o) {
  QuasiNewtonSummary s;
  Eigen::Matrix4d inverse = inverse_curvature;
  Eigen::Vector4d g, g_new, w_new;
  double f = value_and_gradient(m, w, g);
  s.cost = f;
  if (!std::isfinite(f)) return s;
  for (s.iterations = 0; s.iterations < o.max_iterations; ++s.iterations) {
    if (g.lpNorm<Eigen::Infinity>() <= o.gradient_tolerance) {
      s.converged = true;
      break;
    }
    Eigen::Vector4d direction = -inverse * g;
    double slope = g.dot(direction);
    if (!(slope < 0)) {  // not a descent direction: start again from the steepest one
      inverse = Eigen::Matrix4d::Identity() * (1.0 / std::max(1.0, g.norm()));
      direction = -inverse * g;
      slope = g.dot(direction);
    }
    if (-0.5 * slope <= o.function_tolerance * std::max(1.0, std::abs(f))) {  // the model's own decrease is below tolerance
      s.converged = true;
      break;
    }
    double t = 1, f_new = 0;
    for (int halvings = 0;; ++halvings) {
      w_new = w + t * direction;
      f_new = value_and_gradient(m, w_new, g_new);
      if (f_new <= f + 1e-4 * t * slope) break;
      if (halvings == 40) return s;  // no decrease along a descent direction: rounding (not converged)
      // The minimum of the quadratic through f, the slope and f_new, kept within [0.1, 0.5] t
      // (halving when f_new is not finite: outside the box).
      const double excess = f_new - f - slope * t;
      t = std::isfinite(excess) && excess > 0 ? std::clamp(-slope * t * t / (2 * excess), 0.1 * t, 0.5 * t) : 0.5 * t;
    }
    const Eigen::Vector4d step = w_new - w, change = g_new - g;
    const double curvature_along = step.dot(change);
    if (curvature_along > 1e-300) {  // BFGS update of the inverse Hessian
      const double rho = 1 / curvature_along;
      const Eigen::Matrix4d left = Eigen::Matrix4d::Identity() - rho * step * change.transpose();
      inverse = left * inverse * left.transpose() + rho * step * step.transpose();
    }
    const double drop = f - f_new;
    w = w_new;
    g = g_new;
    f = f_new;
    s.cost = f;
    if (drop <= o.function_tolerance * std::max(1.0, std::abs(f))) {
      s.converged = true;
      ++s.iterations;
      break;
    }
  }
  return s;
}

}  // namespace ballistic::analysis::detail

namespace ballistic::analysis::detail {

Refitter::Refitter(const Data& data, const FitOptions& options, const FitResult& fitted)
    : options_(options), steep_(rises_within_two_gaps(data, fitted)) {
  options_.family = fitted.family;
  range_ = level_range(data, options_);
  const Model m = make_model(data, options_, range_);
  double u[4] = {0, 0, 0, 0};
  to_unconstrained(m, options_, fitted, u);
  start_ = to_search(m, u);
  inverse_curvature_ = positive_inverse(hessian(m, start_));
}

FitResult Refitter::refit(const Data& sample) const {
  const Model m = make_model(sample, options_, range_);  // the sample's levels are the data's
  Eigen::Vector4d w = start_;
  QuasiNewtonSummary summary = minimise_from_curvature(m, inverse_curvature_, w);
  if (steep_) {  // a second search, from the sample's own grid start as a fit of it would begin
    double u[4] = {0, 0, 0, 0};
    grid_start(sample, options_, m, range_, u);
    Eigen::Vector4d other = to_search(m, u);
    const QuasiNewtonSummary other_summary = minimise_from_curvature(m, inverse_curvature_, other);
    if (other_summary.converged && (!summary.converged || other_summary.cost < summary.cost)) {
      w = other;
      summary = other_summary;
    }
  }
  FitResult r;
  r.family = options_.family;
  r.task = options_.task;
  double natural[4];
  natural_of_search(m, w, natural);
  r.converged = summary.converged && std::isfinite(natural[0]) && std::isfinite(natural[1]);
  if (!r.converged) r.message = "the refit did not converge";
  set_parameters(m, natural, r);
  add_likelihood(sample, r);
  r.se = {0, 0, 0, 0};
  return r;
}

}  // namespace ballistic::analysis::detail
