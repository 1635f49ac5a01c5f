#include "ballistic/analysis/detection.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Dense>
#include <ceres/autodiff_first_order_function.h>
#include <ceres/gradient_problem.h>
#include <ceres/gradient_problem_solver.h>

#include "ballistic/core/normal.h"
#include "ballistic/core/psychometric.h"

namespace ballistic::analysis {

using core::normal_quantile;
using core::standard_normal_cdf;

double dprime_yes_no(double h, double f) {
  if (!(h > 0 && h < 1 && f > 0 && f < 1)) throw std::domain_error("d': rates must lie strictly between 0 and 1 (use a correction)");
  return normal_quantile(h) - normal_quantile(f);
}

double dprime_yes_no(double hits, double signal, double fas, double noise, RateCorrection c) {
  if (!(signal > 0 && noise > 0 && hits >= 0 && hits <= signal && fas >= 0 && fas <= noise))
    throw std::invalid_argument("d': counts must satisfy 0 <= hits <= signal trials > 0 and 0 <= false alarms <= noise trials > 0");
  const auto rate = [&](double k, double n) {
    switch (c) {
      case RateCorrection::LogLinear: return (k + 0.5) / (n + 1.0);
      case RateCorrection::HalfCount: return k == 0 ? 0.5 / n : k == n ? 1 - 0.5 / n : k / n;
      case RateCorrection::None: break;
    }
    return k / n;
  };
  return dprime_yes_no(rate(hits, signal), rate(fas, noise));
}

double dprime_2afc(double pc) {
  if (!(pc > 0 && pc < 1)) throw std::domain_error("2AFC d': proportion correct must lie strictly between 0 and 1");
  return std::sqrt(2.0) * normal_quantile(pc);
}

namespace {

// Binormal rating model: responses "rating <= k" (k = 0..8) happen when evidence exceeds t_k,
// t_0 > t_1 > ... > t_8. Parameters: mu, log sigma, t_8, then log gaps up to t_0.
struct RatingModel {
  const RatingData* d;
  template <class T>
  bool operator()(const T* u, T* cost) const {
    using std::exp;
    using std::log;
    const T mu = u[0], sigma = exp(u[1]);
    T t[9];
    t[8] = u[2];
    for (int k = 7; k >= 0; --k) t[k] = t[k + 1] + exp(u[3 + (7 - k)]);
    T nll(0.0);
    // P(rating = k) = P(t_k < e <= t_{k-1}), with t_{-1} = +inf and t_9 = -inf.
    for (int k = 0; k < 10; ++k) {
      const T cdf_hi_n = k == 0 ? T(1.0) : standard_normal_cdf(t[k - 1]);
      const T cdf_lo_n = k == 9 ? T(0.0) : standard_normal_cdf(t[k]);
      const T cdf_hi_s = k == 0 ? T(1.0) : standard_normal_cdf((t[k - 1] - mu) / sigma);
      const T cdf_lo_s = k == 9 ? T(0.0) : standard_normal_cdf((t[k] - mu) / sigma);
      T pn = cdf_hi_n - cdf_lo_n, ps = cdf_hi_s - cdf_lo_s;
      if (pn < T(1e-12)) pn = T(1e-12);
      if (ps < T(1e-12)) ps = T(1e-12);
      if (d->noise[k] > 0) nll -= T(d->noise[k]) * log(pn);
      if (d->signal[k] > 0) nll -= T(d->signal[k]) * log(ps);
    }
    *cost = nll;
    using std::isfinite;
    return isfinite(*cost);
  }
};

RocFit from_classification(const RatingData& d, int points) {
  RocFit r;
  r.points = points;
  r.d_a = dprime_yes_no(d.signal_yes, d.signal_n, d.noise_yes, d.noise_n);
  r.mu = r.d_a;
  // Var d' = H(1 - H) / (N_s phi(z_H)^2) + F(1 - F) / (N_n phi(z_F)^2) (Macmillan & Creelman),
  // at the log-linear rates the d' uses.
  const auto part = [](double k, double n) {
    const double p = (k + 0.5) / (n + 1.0), z = normal_quantile(p);
    const double phi = std::exp(-0.5 * z * z) / std::sqrt(2.0 * M_PI);
    return p * (1.0 - p) / (n * phi * phi);
  };
  r.d_a_se = std::sqrt(part(d.signal_yes, d.signal_n) + part(d.noise_yes, d.noise_n));
  return r;
}

// The standard error of d_a at the fit u (mu, log sigma, criteria): the inverse of the negative
// log-likelihood's Hessian (central differences of its exact gradient), by the delta method
// through d_a(mu, sigma). NaN when the curvature is not positive definite.
double d_a_standard_error(const ceres::FirstOrderFunction& nll, const double* u) {
  constexpr int n = 11;
  Eigen::Matrix<double, n, n> h;
  double up[n], down[n], cost, gu[n], gd[n];
  for (int i = 0; i < n; ++i) {
    std::copy(u, u + n, up);
    std::copy(u, u + n, down);
    const double step = 1e-5 * std::max(1.0, std::abs(u[i]));
    up[i] += step;
    down[i] -= step;
    if (!nll.Evaluate(up, &cost, gu) || !nll.Evaluate(down, &cost, gd)) return NAN;
    for (int j = 0; j < n; ++j) h(i, j) = (gu[j] - gd[j]) / (2 * step);
  }
  h = 0.5 * (h + h.transpose()).eval();
  const Eigen::LDLT<Eigen::Matrix<double, n, n>> ldlt(h);
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive() || !(ldlt.vectorD().array() > 0).all()) return NAN;
  const Eigen::Matrix<double, n, n> cov = ldlt.solve(Eigen::Matrix<double, n, n>::Identity());
  const double mu = u[0], s2 = std::exp(2 * u[1]);
  const Eigen::Vector2d g(std::sqrt(2.0 / (1.0 + s2)), -mu * std::sqrt(2.0) * s2 * std::pow(1.0 + s2, -1.5));
  const double var = g.dot(cov.topLeftCorner<2, 2>() * g);
  return var > 0 ? std::sqrt(var) : NAN;
}

}  // namespace

RocFit sensitivity_from_ratings(const RatingData& d) {
  double ns = 0, nn = 0;
  for (int k = 0; k < 10; ++k) {
    if (d.signal[k] < 0 || d.noise[k] < 0) throw std::invalid_argument("ratings: counts must not be negative");
    ns += d.signal[k];
    nn += d.noise[k];
  }
  // Interior ROC points: cumulative criteria where both rates lie strictly inside (0, 1).
  int points = 0;
  double cs = 0, cn = 0;
  for (int k = 0; k < 9; ++k) {
    if (d.signal[k] == 0 && d.noise[k] == 0) continue;  // the same point as the previous criterion
    cs += d.signal[k];
    cn += d.noise[k];
    if (cs > 0 && cs < ns && cn > 0 && cn < nn) ++points;
  }
  if (ns == 0 || nn == 0 || points < 2) return from_classification(d, points);

  // Start: equal variance, criteria at the noise quantiles of the observed cumulative rates.
  double u[11];
  u[0] = 1.0;
  u[1] = 0.0;
  double t[9];
  cn = 0;
  for (int k = 0; k < 9; ++k) {
    cn += d.noise[k];
    const double rate = std::clamp((cn + 0.5) / (nn + 1), 0.01, 0.99);
    t[k] = -normal_quantile(rate);  // P(e > t_k | noise) = rate
  }
  for (int k = 7; k >= 0; --k) t[k] = std::max(t[k], t[k + 1] + 0.05);
  u[2] = t[8];
  for (int k = 7; k >= 0; --k) u[3 + (7 - k)] = std::log(t[k] - t[k + 1]);
  auto* nll = new ceres::AutoDiffFirstOrderFunction<RatingModel, 11>(new RatingModel{&d});
  ceres::GradientProblem problem(nll);  // owns nll
  ceres::GradientProblemSolver::Options options;
  options.logging_type = ceres::SILENT;
  options.max_num_iterations = 1000;
  options.function_tolerance = 1e-14;
  options.gradient_tolerance = 1e-12;
  options.parameter_tolerance = 1e-12;
  ceres::GradientProblemSolver::Summary summary;
  ceres::Solve(options, problem, u, &summary);
  const double mu = u[0], sigma = std::exp(u[1]);
  if (!summary.IsSolutionUsable() || !std::isfinite(mu) || !std::isfinite(sigma) || sigma < 0.05 || sigma > 20)
    return from_classification(d, points);
  RocFit r;
  r.mu = mu;
  r.sigma = sigma;
  r.d_a = mu * std::sqrt(2.0 / (1.0 + sigma * sigma));
  r.d_a_se = d_a_standard_error(*nll, u);
  r.from_ratings = true;
  r.points = points;
  return r;
}

Line regression_with_origin(const std::vector<double>& e, const std::vector<double>& d) {
  if (e.size() != d.size() || e.empty()) throw std::invalid_argument("regression: need matching, non-empty columns");
  double n = 1, sx = 0, sy = 0, sxx = 0, sxy = 0;  // the origin counts as one point
  for (std::size_t i = 0; i < e.size(); ++i) {
    if (!std::isfinite(e[i]) || !std::isfinite(d[i])) throw std::invalid_argument("regression: values must be finite");
    n += 1; sx += e[i]; sy += d[i]; sxx += e[i] * e[i]; sxy += e[i] * d[i];
  }
  const double det = n * sxx - sx * sx;
  if (!(det > 0)) throw std::invalid_argument("regression: the errors are all zero");
  Line l;
  l.slope = (n * sxy - sx * sy) / det;
  l.intercept = (sy - l.slope * sx) / n;
  return l;
}

double magnitude_at(const Line& l, double dprime) {
  if (!(l.slope > 0)) throw std::domain_error("threshold: the line's slope must be positive");
  return (dprime - l.intercept) / l.slope;
}

}  // namespace ballistic::analysis
