#include "ballistic/analysis/fit.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <stdexcept>

#include <Eigen/Dense>
#include <ceres/autodiff_first_order_function.h>
#include <ceres/gradient_problem.h>
#include <ceres/gradient_problem_solver.h>

#include "ballistic/core/normal.h"
#include "likelihood_model.h"
#include "quasi_newton.h"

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

// The coarse grid of starting points: threshold parameters across the levels, and exponents,
// widths or intercepts typical of the family (unconstrained coordinates). Fixed-size: a refit
// that searches it allocates nothing.
struct StartGrid {
  std::array<double, 7> alphas{};
  std::array<double, 4> betas{};
  int beta_count = 0;
  double fourth = 0;  // the guess rate or criterion from the response rate at the lowest level
};

StartGrid start_grid(const Data& data, const FitOptions& o, const Model& m, const LevelRange& range) {
  StartGrid g;
  const double lo = range.lo, hi = range.hi;
  for (int i = 0; i < 7; ++i) {
    const double t = (i + 0.5) / 7.0;
    g.alphas[i] = range.positive_only ? std::log(lo) + t * (std::log(hi) - std::log(lo)) : lo + t * (hi - lo);
  }
  const core::FamilyTraits& t = core::traits(o.family);
  for (double b : t.beta_starts()) {
    const double beta = t.width ? b * (hi - lo) : b;
    g.betas[g.beta_count++] = t.positive_beta ? std::log(beta) : beta;
  }
  const double low_rate = std::clamp((data.k.front() + 0.5) / (data.n.front() + 1.0), 0.02, o.gamma_max - 0.02);
  if (m.fourth_free) g.fourth = m.sdt_yes_no() ? -normal_quantile(low_rate) : logit(low_rate / o.gamma_max);
  return g;
}

// The start: the grid's best cell, or an earlier fit's parameters (a refit).
void starting_point(const Model& m, const FitOptions& o, const StartGrid& g, const FitResult* start, double u[4]) {
  u[2] = 0.0;  // lambda in the middle of its range
  u[3] = g.fourth;
  if (start) {
    to_unconstrained(m, o, *start, u);
    return;
  }
  double best = std::numeric_limits<double>::infinity();
  double best_u[2] = {g.alphas[3], g.betas[1]};
  for (double a : g.alphas)
    for (int j = 0; j < g.beta_count; ++j) {
      u[0] = a;
      u[1] = g.betas[j];
      double c = 0;
      m(u, &c);
      if (c < best) { best = c; best_u[0] = a; best_u[1] = g.betas[j]; }
    }
  u[0] = best_u[0];
  u[1] = best_u[1];
}

// A solution with an extreme exponent or a threshold parameter far outside the tested levels
// may be a poor optimum reached from the grid's cell.
bool suspicious(const Model& m, const LevelRange& range, const double u[4]) {
  double a, b, l, f;
  m.natural(u, a, b, l, f);
  if (core::traits(m.family).exponent && (b > 5.0 || b < 0.2)) return true;
  if (range.positive_only) return a < range.lo / 10 || a > range.hi * 10;
  return a < range.lo - (range.hi - range.lo) || a > range.hi + (range.hi - range.lo);
}

// Minimises the negative log-likelihood from u; when the solution looks degenerate (and this is
// not a refit), two canonical starts (mid and high threshold, unit exponent) are tried too, and
// the best of the three is kept in u.
ceres::GradientProblemSolver::Summary minimise(const Model& m, const LevelRange& range, const StartGrid& g, bool refit, double u[4]) {
  ceres::GradientProblem problem(new ceres::AutoDiffFirstOrderFunction<Model, 4>(new Model(m)));
  const ceres::GradientProblemSolver::Options options = solver_options();
  ceres::GradientProblemSolver::Summary summary;
  ceres::Solve(options, problem, u, &summary);
  if (refit || (summary.IsSolutionUsable() && !suspicious(m, range, u))) return summary;
  for (int which : {3, 6}) {
    const bool width = core::traits(m.family).width;
    double v[4] = {g.alphas[which], width ? g.betas[2] : 0.0, 0.0, m.fourth_free ? g.fourth : 0.0};  // log 1, or no intercept
    ceres::GradientProblemSolver::Summary other;
    ceres::Solve(options, problem, v, &other);
    if (other.IsSolutionUsable() && (!summary.IsSolutionUsable() || other.final_cost < summary.final_cost)) {
      std::copy(v, v + 4, u);
      summary = other;
    }
  }
  return summary;
}

// Standard errors from the observed information in natural parameters; parameters that are
// fixed or sit on a bound have none (0).
void add_standard_errors(const Model& m, const FitOptions& o, const double theta[4], FitResult& r) {
  const double l = theta[2], f = theta[3];
  std::vector<int> free_params = {0, 1};
  if (m.lambda_free && l > o.lambda_min + 1e-4 && l < o.lambda_max - 1e-4) free_params.push_back(2);
  if (m.fourth_free && (m.sdt_yes_no() || (f > 1e-4 && f < o.gamma_max - 1e-4))) free_params.push_back(3);
  const auto nll = [&](const double* t) { return m.nll_natural(t[0], t[1], t[2], t[3]); };
  const int q = static_cast<int>(free_params.size());
  Eigen::MatrixXd h(q, q);
  double step[4];
  for (int i = 0; i < 4; ++i) step[i] = 1e-4 * std::max(std::abs(theta[i]), 1e-2);
  for (int i = 0; i < q; ++i)
    for (int j = i; j < q; ++j) {
      const int pi = free_params[i], pj = free_params[j];
      double t[4];
      double s = 0;
      for (int si : {1, -1})
        for (int sj : {1, -1}) {
          std::copy(theta, theta + 4, t);
          t[pi] += si * step[pi];
          t[pj] += sj * step[pj];
          s += si * sj * nll(t);
        }
      h(i, j) = h(j, i) = s / (4 * step[pi] * step[pj]);
    }
  Eigen::LDLT<Eigen::MatrixXd> ldlt(h);
  double* se[4] = {&r.se.alpha, &r.se.beta, &r.se.lambda, &r.se.gamma};
  if (ldlt.info() == Eigen::Success && ldlt.isPositive() && (ldlt.vectorD().array() > 0).all()) {
    const Eigen::MatrixXd cov = ldlt.solve(Eigen::MatrixXd::Identity(q, q));
    for (int i = 0; i < q; ++i) *se[free_params[i]] = std::sqrt(std::max(0.0, cov(i, i)));
    if (m.sdt_yes_no() && q == 4) r.se.gamma *= std::exp(-0.5 * f * f) / std::sqrt(2 * M_PI);  // delta method for Phi(-c)
  } else if (r.message.empty()) {
    r.message = "standard errors unavailable: the information matrix is not positive definite";
  }
}

FitResult fit_impl(const Data& data, const FitOptions& o, const FitResult* start, bool standard_errors) {
  const LevelRange range = level_range(data, o);
  Model m = make_model(data, o, range);
  const StartGrid grid = start_grid(data, o, m, range);
  double u[4] = {0, 0, 0, 0};
  starting_point(m, o, grid, start, u);
  const double grid_best[4] = {u[0], u[1], 0.0, m.fourth_free ? grid.fourth : 0.0};
  const ceres::GradientProblemSolver::Summary summary = minimise(m, range, grid, start != nullptr, u);

  FitResult r;
  r.family = o.family;
  r.task = o.task;
  double a, b, l, f;
  m.natural(u, a, b, l, f);
  const bool finite = std::isfinite(a) && std::isfinite(b) && std::isfinite(l) && std::isfinite(f);
  r.converged = summary.IsSolutionUsable() && summary.termination_type == ceres::CONVERGENCE && finite;
  if (!r.converged) {
    r.message = "the solver did not converge: " + summary.message;
    if (!finite) m.natural(grid_best, a, b, l, f);  // report the start rather than NaN
  }
  const double natural[4] = {a, b, l, f};
  set_parameters(m, natural, r);
  add_likelihood(data, r);
  r.se = {0, 0, 0, 0};
  if (standard_errors) {
    const double theta[4] = {a, b, l, f};
    add_standard_errors(m, o, theta, r);
  }
  return r;
}

}  // namespace

FitResult fit(const Data& data, const FitOptions& o) { return fit_impl(data, o, nullptr, true); }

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
    const double theta[4] = {r.params.alpha, r.params.beta, r.params.lambda, m.sdt_yes_no() ? r.criterion : r.params.gamma};
    add_standard_errors(m, options, theta, r);
  }
  return r;
}

namespace detail {

void grid_start(const Data& data, const FitOptions& o, const Model& m, const LevelRange& range, double u[4]) {
  starting_point(m, o, start_grid(data, o, m, range), nullptr, u);
}

FitResult line_search_refit(const Data& data, const FitOptions& o, const FitResult& start) {
  return fit_impl(data, o, &start, false);
}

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
