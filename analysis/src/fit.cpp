#include "ballistic/analysis/fit.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <stdexcept>

#include <Eigen/Dense>
#include <ceres/gradient_problem_solver.h>

#include "ballistic/core/normal.h"
#include "likelihood_model.h"
#include "cold_fit.h"
#include "newton.h"
#include "refitter.h"
#include "reference_fits.h"
#include "start_grid.h"

namespace ballistic::analysis {

using core::Family;
using core::is_sdt;
using core::normal_cdf;
using core::normal_quantile;
using core::Task;

Data Data::grouped(std::vector<double> level, std::vector<double> k, std::vector<double> n) {
  if (level.size() != k.size() || level.size() != n.size()) throw std::invalid_argument("data: columns differ in length");
  std::map<double, std::pair<double, double>> by_level;
  for (std::size_t i = 0; i < level.size(); ++i) {
    const std::string row = "row " + std::to_string(i + 1);
    if (!std::isfinite(level[i]) || !std::isfinite(k[i]) || !std::isfinite(n[i]))
      throw std::invalid_argument("data " + row + ": values must be finite numbers");
    if (n[i] <= 0) throw std::invalid_argument("data " + row + ": n must be positive");
    if (k[i] < 0 || k[i] > n[i]) throw std::invalid_argument("data " + row + ": k must lie between 0 and n");
    auto& [kk, nn] = by_level[level[i]];
    kk += k[i];
    nn += n[i];
  }
  // Levels a staircase reaches by different paths differ in their last bits (0.4 - 0.12 + 0.08
  // is not 0.36): within 1e-9 (relative) they are one level, the first of them.
  Data d;
  for (const auto& [x, kn] : by_level) {
    if (!d.level.empty() && x - d.level.back() <= 1e-9 * std::max(1.0, std::abs(d.level.back()))) {
      d.k.back() += kn.first;
      d.n.back() += kn.second;
      continue;
    }
    d.level.push_back(x);
    d.k.push_back(kn.first);
    d.n.push_back(kn.second);
  }
  return d;
}

Data Data::trials(const std::vector<double>& level, const std::vector<int>& response) {
  if (level.size() != response.size()) throw std::invalid_argument("data: columns differ in length");
  std::vector<double> k(level.size()), n(level.size(), 1.0);
  for (std::size_t i = 0; i < level.size(); ++i) {
    if (response[i] != 0 && response[i] != 1)
      throw std::invalid_argument("data row " + std::to_string(i + 1) + ": response must be 0 or 1");
    k[i] = response[i];
  }
  return grouped(level, k, n);
}

double Data::total() const {
  double t = 0;
  for (double x : n) t += x;
  return t;
}

double FitResult::probability(double x) const {
  const double fourth = is_sdt(family) && task == Task::YesNo ? criterion : params.gamma;
  return core::probability(family, task, params.alpha, params.beta, params.lambda, fourth, x);
}

namespace detail {

LevelRange level_range(const Data& data, const FitOptions& o) {
  if (data.level.size() < 2) throw std::invalid_argument("fit: need at least two distinct levels");
  if (!(o.lambda_min >= 0 && o.lambda_max >= o.lambda_min && o.lambda_max < 0.5))
    throw std::invalid_argument("fit: lapse bounds must satisfy 0 <= min <= max < 0.5");
  LevelRange r{data.level.front(), data.level.back(), core::traits(o.family).positive_levels};
  if (!r.positive_only) return r;
  for (double x : data.level)
    if (x < 0) throw std::invalid_argument("fit: the " + std::string(core::family_name(o.family)) + " family needs levels >= 0");
  r.lo = std::numeric_limits<double>::infinity();
  for (double x : data.level) if (x > 0) r.lo = std::min(r.lo, x);
  if (!std::isfinite(r.lo) || r.lo == r.hi) throw std::invalid_argument("fit: need at least two distinct positive levels");
  return r;
}

Model make_model(const Data& data, const FitOptions& o, const LevelRange& range) {
  Model m{&data, o.family, o.task, o.lambda_min, o.lambda_max, o.lambda_max > o.lambda_min, false, 0.0, o.gamma_max, {}, {}};
  m.alpha_log = core::traits(o.family).positive_levels;  // looked up once, not at every evaluation
  m.beta_log = core::traits(o.family).positive_beta;
  const double lo = range.lo, hi = range.hi, span = hi - lo;
  if (range.positive_only) {
    m.u_lo[0] = std::log(lo) - 5; m.u_hi[0] = std::log(hi) + 5;
    m.u_lo[1] = std::log(0.05); m.u_hi[1] = std::log(50.0);
    if (!m.log_beta()) { m.u_lo[1] = -3.0; m.u_hi[1] = 3.0; }
  } else {
    m.u_lo[0] = lo - 5 * span; m.u_hi[0] = hi + 5 * span;
    m.u_lo[1] = std::log(1e-4 * span); m.u_hi[1] = std::log(100 * span);
  }
  m.u_lo[2] = -30; m.u_hi[2] = 30;
  m.u_lo[3] = -30; m.u_hi[3] = 30;
  if (o.task == Task::YesNo) {
    m.fourth_free = o.fixed_gamma < 0;
    if (!m.fourth_free) {
      if (!(o.fixed_gamma > 0 && o.fixed_gamma < 1)) throw std::invalid_argument("fit: a fixed guess rate must lie in (0, 1)");
      m.fourth_fixed = m.sdt_yes_no() ? -normal_quantile(o.fixed_gamma) : o.fixed_gamma;
    }
  }
  return m;
}

void to_unconstrained(const Model& m, const FitOptions& o, const FitResult& fit, double u[4]) {
  const Parameters& p = fit.params;
  u[0] = m.log_alpha() ? std::log(std::max(p.alpha, 1e-300)) : p.alpha;
  u[1] = m.log_beta() ? std::log(std::max(p.beta, 1e-300)) : p.beta;
  if (m.lambda_free) u[2] = logit(std::clamp((p.lambda - o.lambda_min) / (o.lambda_max - o.lambda_min), 1e-6, 1 - 1e-6));
  if (m.fourth_free) u[3] = m.sdt_yes_no() ? fit.criterion : logit(std::clamp(p.gamma / o.gamma_max, 1e-6, 1 - 1e-6));
}

ceres::GradientProblemSolver::Options solver_options() {
  ceres::GradientProblemSolver::Options options;
  options.max_num_iterations = 500;
  options.function_tolerance = 1e-11;
  options.gradient_tolerance = 1e-9;
  options.parameter_tolerance = 1e-10;
  options.logging_type = ceres::SILENT;
  return options;
}

void set_parameters(const Model& m, const double natural[4], FitResult& r) {
  r.params.alpha = natural[0];
  r.params.beta = natural[1];
  r.params.lambda = natural[2];
  if (m.sdt_yes_no()) {
    r.criterion = natural[3];
    r.params.gamma = normal_cdf(-natural[3]);
  } else {
    r.params.gamma = m.task == Task::YesNo ? natural[3] : 0.5;
  }
}

bool rises_within_two_gaps(const Data& data, const FitResult& fitted, bool beyond_ends) {
  const double low = fitted.params.gamma, span = 1 - fitted.params.gamma - fitted.params.lambda;
  const std::size_t n = data.level.size();
  const auto level = [&](std::size_t i) {  // i = 0 and n + 1: a gap beyond each end
    if (i == 0) return data.level[0] - (data.level[1] - data.level[0]);
    if (i == n + 1) return data.level[n - 1] + (data.level[n - 1] - data.level[n - 2]);
    return data.level[i - 1];
  };
  for (std::size_t i = beyond_ends ? 0 : 1; i + 2 <= (beyond_ends ? n + 1 : n); ++i)
    if (fitted.probability(level(i)) < low + 0.1 * span && fitted.probability(level(i + 2)) > low + 0.9 * span) return true;
  return false;
}

void add_likelihood(const Data& data, FitResult& r) {
  r.loglik = 0;
  r.deviance = 0;
  for (std::size_t i = 0; i < data.level.size(); ++i) {
    const double p = std::clamp(r.probability(data.level[i]), kEps, 1 - kEps);
    const double k = data.k[i], n = data.n[i];
    r.loglik += std::lgamma(n + 1) - std::lgamma(k + 1) - std::lgamma(n - k + 1) + k * std::log(p) + (n - k) * std::log(1 - p);
    if (k > 0) r.deviance += 2 * k * std::log(k / (n * p));
    if (n - k > 0) r.deviance += 2 * (n - k) * std::log((n - k) / (n * (1 - p)));
  }
}

}  // namespace detail

namespace {

using namespace detail;

// Standard errors from the observed information in natural parameters, by the exact Hessian at
// r's parameters; parameters that are fixed or sit on a bound have none (0).
// w and h_search: the fit's search coordinates and the Hessian there.
void add_standard_errors(const Model& m, const FitOptions& o, const Eigen::Vector4d& w, const Eigen::Matrix4d& h_search, FitResult& r) {
  const bool finite = h_search.allFinite();
  const Eigen::Vector4d scale = natural_scale(m, w);
  const double l = r.params.lambda, f = m.sdt_yes_no() ? r.criterion : r.params.gamma;
  // A threshold or slope held at the box's edge has a gradient there: H / (J_i J_j) would not be
  // the natural Hessian, and the data do not pin it down anyway.
  const auto inside = [&](int i) { return w[i] > m.u_lo[i] + 1e-9 && w[i] < m.u_hi[i] - 1e-9; };
  int free_params[4] = {0, 0, 0, 0}, q = 0;
  for (int i : {0, 1})
    if (inside(i)) free_params[q++] = i;
  if (m.lambda_free && l > o.lambda_min + 1e-4 && l < o.lambda_max - 1e-4) free_params[q++] = 2;
  if (m.fourth_free && (m.sdt_yes_no() || (f > 1e-4 && f < o.gamma_max - 1e-4))) free_params[q++] = 3;
  Eigen::MatrixXd h(q, q);
  for (int i = 0; i < q; ++i)
    for (int j = 0; j < q; ++j) {
      const int pi = free_params[i], pj = free_params[j];
      h(i, j) = h_search(pi, pj) / (scale[pi] * scale[pj]);  // at an optimum, the natural Hessian
    }
  Eigen::LDLT<Eigen::MatrixXd> ldlt(h);
  double* se[4] = {&r.se.alpha, &r.se.beta, &r.se.lambda, &r.se.gamma};
  if (finite && h.allFinite() && ldlt.info() == Eigen::Success && ldlt.isPositive() && (ldlt.vectorD().array() > 0).all()) {
    const Eigen::MatrixXd cov = ldlt.solve(Eigen::MatrixXd::Identity(q, q));
    for (int i = 0; i < q; ++i) *se[free_params[i]] = std::sqrt(std::max(0.0, cov(i, i)));
    if (m.sdt_yes_no() && m.fourth_free) r.se.gamma *= std::exp(-0.5 * f * f) / std::sqrt(2 * M_PI);  // delta method for Phi(-c)
  } else if (r.message.empty()) {
    r.message = "standard errors unavailable: the information matrix is not positive definite";
  }
}

// The same at r's parameters.
void add_standard_errors(const Model& m, const FitOptions& o, FitResult& r) {
  double u[4] = {0, 0, 0, 0};
  to_unconstrained(m, o, r, u);
  const Eigen::Vector4d w = to_search(m, u);
  Eigen::Vector4d gradient;
  Eigen::Matrix4d h = Eigen::Matrix4d::Constant(std::numeric_limits<double>::quiet_NaN());  // left so where the cost is not finite
  (void)cost_with_derivatives(m, w, gradient, h);
  add_standard_errors(m, o, w, h, r);
}

enum class Solver { Newton, LineSearch };

FitResult fit_impl(const Data& data, const FitOptions& o, const FitResult* start, Solver solver, bool standard_errors) {
  const LevelRange range = level_range(data, o);
  Model m = make_model(data, o, range);
  StartGrid grid = start_grid(data, o, m, range);
  double u[4] = {0, 0, 0, 0};
  if (solver == Solver::LineSearch) starting_point(m, o, grid, start, u);
  else std::copy_n(cell_start(grid, 3, 1).begin(), 4, u);  // the middle cell
  const double fallback[4] = {u[0], u[1], 0.0, m.fourth_free ? grid.fourth : 0.0};  // reported should a fit end nowhere
  double natural[4];
  bool converged = false;
  std::string why;
  Eigen::Vector4d w = Eigen::Vector4d::Zero();
  Eigen::Matrix4d hessian = Eigen::Matrix4d::Constant(std::numeric_limits<double>::quiet_NaN());
  if (solver == Solver::Newton) {
    const NewtonSummary summary = minimise_cold(m, range, grid, w);
    natural_of_search(m, w, natural);
    hessian = summary.hessian;
    converged = summary.converged;
    if (!converged) why = "Newton's method stopped after " + std::to_string(summary.iterations) + " steps";
  } else {
    const ceres::GradientProblemSolver::Summary summary = line_search_minimise(m, range, grid, start != nullptr, u);
    m.natural(u, natural[0], natural[1], natural[2], natural[3]);
    converged = summary.IsSolutionUsable() && summary.termination_type == ceres::CONVERGENCE;
    why = summary.message;
  }
  FitResult r;
  r.family = o.family;
  r.task = o.task;
  const bool finite = std::all_of(natural, natural + 4, [](double v) { return std::isfinite(v); });
  r.converged = converged && finite;
  if (!r.converged) {
    r.message = "the solver did not converge: " + why;
    if (!finite) m.natural(fallback, natural[0], natural[1], natural[2], natural[3]);  // rather than NaN
  }
  set_parameters(m, natural, r);
  add_likelihood(data, r);
  r.se = {0, 0, 0, 0};
  if (standard_errors && solver == Solver::Newton && finite) add_standard_errors(m, o, w, hessian, r);
  else if (standard_errors) add_standard_errors(m, o, r);
  return r;
}

}  // namespace

FitResult fit(const Data& data, const FitOptions& o) { return fit_impl(data, o, nullptr, Solver::Newton, true); }

FitResult fit_best(const Data& data, FitOptions options, const std::vector<core::Family>& families, const Target* reaching) {
  std::optional<FitResult> best;
  std::string why;
  for (core::Family family : families) {
    options.family = family;
    try {
      FitResult r = fit(data, options);
      if (r.converged && reaching) (void)threshold(r, *reaching);  // throws std::domain_error when it never gets there
      if (r.converged && (!best || r.loglik > best->loglik)) best = std::move(r);
    } catch (const std::invalid_argument& e) {
      why = e.what();
    } catch (const std::domain_error& e) {
      why = e.what();
    }
  }
  if (!best) throw std::invalid_argument("fit_best: no family fits" + (why.empty() ? std::string() : " (" + why + ")"));
  return *best;
}

FitResult refit(const Data& data, const FitOptions& o, const FitResult& start, bool standard_errors) {
  FitOptions options = o;
  options.family = start.family;
  FitResult r = detail::Refitter(data, options, start).refit(data);
  if (standard_errors && r.converged) {
    const Model m = make_model(data, options, level_range(data, options));
    add_standard_errors(m, options, r);
  }
  return r;
}

namespace detail {

void grid_start(const Data& data, const FitOptions& o, const Model& m, const LevelRange& range, double u[4]) {
  StartGrid g = start_grid(data, o, m, range);
  starting_point(m, o, g, nullptr, u);
}

FitResult line_search_refit(const Data& data, const FitOptions& o, const FitResult& start) {
  return fit_impl(data, o, &start, Solver::LineSearch, false);
}

FitResult line_search_fit(const Data& data, const FitOptions& o) { return fit_impl(data, o, nullptr, Solver::LineSearch, true); }

}  // namespace detail

double threshold(const FitResult& r, const Target& t) {
  const Parameters& p = r.params;
  const auto core_inverse = [&](double f) { return core::sigmoid_inverse(r.family, p.alpha, p.beta, f); };
  if (is_sdt(r.family)) {
    double d = t.value;
    if (t.kind == Target::Kind::Probability) {
      const double core = (t.value - 0.5 * p.lambda) / (1 - p.lambda);
      if (!(core > 0 && core < 1)) throw std::domain_error("threshold: the fitted function never reaches the target");
      d = r.task == Task::TwoInterval ? std::sqrt(2.0) * normal_quantile(core) : normal_quantile(core) + r.criterion;
    }
    if (!(d > 0)) throw std::domain_error("threshold: the target is at or below chance (d' <= 0)");
    if (r.family == Family::SignalDetectionLinear) {
      const double e = p.alpha * (d - p.beta);
      if (!(e > 0)) throw std::domain_error("threshold: the fitted line is above the target at zero error");
      return e;
    }
    return p.alpha * std::pow(d, 1 / p.beta);
  }
  if (t.kind == Target::Kind::Probability) return core_inverse((t.value - p.gamma) / (1 - p.gamma - p.lambda));
  if (r.task == Task::TwoInterval) return core_inverse(2 * normal_cdf(t.value / std::sqrt(2.0)) - 1);
  if (!(p.gamma > 0 && p.gamma < 1)) throw std::domain_error("threshold: d' needs a guess rate strictly between 0 and 1");
  const double hit = normal_cdf(t.value + normal_quantile(p.gamma));
  return core_inverse((hit - p.gamma) / (1 - p.gamma));
}

bool slope_at_bound(const Data& data, const FitOptions& options, const FitResult& r) {
  FitOptions o = options;
  o.family = r.family;
  const detail::Model m = detail::make_model(data, o, detail::level_range(data, o));
  double u[4] = {0, 0, 0, 0};
  detail::to_unconstrained(m, o, r, u);
  return u[1] < m.u_lo[1] + 1e-3 || u[1] > m.u_hi[1] - 1e-3;
}

}  // namespace ballistic::analysis
