#include "cold_fit.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <ceres/autodiff_first_order_function.h>
#include <ceres/gradient_problem.h>

#include "data_start.h"

namespace ballistic::analysis::detail {
namespace {

// A solution with an extreme exponent or a threshold parameter far outside the tested levels
// may be a poor optimum.
bool suspicious_natural(const Model& m, const LevelRange& range, double alpha, double beta) {
  if (core::traits(m.family).exponent && (beta > 5.0 || beta < 0.2)) return true;
  if (range.positive_only) return alpha < range.lo / 10 || alpha > range.hi * 10;
  return alpha < range.lo - (range.hi - range.lo) || alpha > range.hi + (range.hi - range.lo);
}

// Whether a fit of negative log-likelihood `cost` fits the data poorly: its deviance above the 90th
// percentile of chi-squared with a degree of freedom per level beyond two (normal approximation).
// A poor fit may be a poor minimum of a likelihood with more than one.
bool fits_poorly(const Data& data, double cost) {
  double saturated = 0;
  for (std::size_t i = 0; i < data.level.size(); ++i) {
    const double k = data.k[i], n = data.n[i];
    if (k > 0) saturated -= k * std::log(k / n);
    if (n - k > 0) saturated -= (n - k) * std::log((n - k) / n);
  }
  const double df = std::max(1.0, static_cast<double>(data.level.size()) - 2);
  return 2 * (cost - saturated) > df + 1.28 * std::sqrt(2 * df);
}

// Whether a free lapse or guess rate lies at a bound (within 1e-6): there a likelihood often has
// a second minimum, a steeper function with lapses or guesses inside their ranges.
bool at_a_bound(const Model& m, const double natural[4]) {
  const double l = natural[2], f = natural[3];
  if (m.lambda_free && (l < m.lmin + 1e-6 || l > m.lmax - 1e-6)) return true;
  return m.fourth_free && !m.sdt_yes_no() && (f < 1e-6 || f > m.gmax - 1e-6);
}

bool suspicious(const Model& m, const LevelRange& range, const double u[4]) {
  double a, b, l, f;
  m.natural(u, a, b, l, f);
  return suspicious_natural(m, range, a, b);
}

// The limit of a steep function w (search coordinates) as a step: the slope at the bound of the box
// where the function is steepest, and the threshold where the level nearest the step keeps its
// probability. The cost may fall towards it along a valley that Newton's steps creep along.
Eigen::Vector4d steep_limit(const Model& m, const Eigen::Vector4d& w) {
  const bool width = core::traits(m.family).width;
  const auto position = [&](double x) { return width ? x : std::log(x); };  // the level as w0 measures it
  const auto z_of = [&](double x, double w1) { return width ? (x - w[0]) * std::exp(-w1) : (std::log(x) - w[0]) * std::exp(w1); };
  double nearest = 0, z = std::numeric_limits<double>::infinity();
  for (double x : m.data->level)
    if ((width || x > 0) && std::abs(z_of(x, w[1])) < std::abs(z)) {
      z = z_of(x, w[1]);
      nearest = x;
    }
  Eigen::Vector4d limit = w;
  limit[1] = width ? m.u_lo[1] : m.u_hi[1];
  if (std::isfinite(z)) limit[0] = width ? position(nearest) - z * std::exp(limit[1]) : position(nearest) - z * std::exp(-limit[1]);
  return limit;
}

// The searches of one fit and the lowest minimum they found: of two within rounding of each
// other, a converged one.
class Searches {
 public:
  explicit Searches(const Model& m) : m_(m) {}
  void from(Eigen::Vector4d w) {
    const NewtonSummary s = minimise_newton(m_, w);
    const double near = 1e-12 * std::max(1.0, std::abs(best_.cost));
    const bool lower = s.cost < best_.cost - near, level = s.cost <= best_.cost + near;
    if (!any_ || !std::isfinite(best_.cost) || lower || (level && s.converged && !best_.converged)) {
      best_ = s;
      w_ = w;
      any_ = true;
    }
  }
  void from(const std::array<double, 4>& u) { from(to_search(m_, u.data())); }
  const NewtonSummary& best() const { return best_; }
  const Eigen::Vector4d& where() const { return w_; }

 private:
  const Model& m_;
  bool any_ = false;
  NewtonSummary best_;
  Eigen::Vector4d w_ = Eigen::Vector4d::Zero();
};

// Whether Newton's minimum (summary s, natural parameters `natural`) may not be the likelihood's
// lowest: see minimise_cold. `steep` says whether it rises within two gaps between levels.
bool doubtful(const Model& m, const LevelRange& range, const NewtonSummary& s, const double natural[4], bool steep) {
  const bool kinked = m.family == Family::SignalDetectionLinear;
  const bool both_rates = m.lambda_free && m.fourth_free && !m.sdt_yes_no();
  return !s.converged || kinked || both_rates || steep || at_a_bound(m, natural) || fits_poorly(*m.data, s.cost) ||
         suspicious_natural(m, range, natural[0], natural[1]);
}

bool is_steep(const Model& m, const double natural[4]) {
  FitResult r;
  r.family = m.family;
  r.task = m.task;
  set_parameters(m, natural, r);
  return rises_within_two_gaps(*m.data, r, true);
}

// Every other start: the grid's local minima and its slopes' best cells, the canonical starts, the
// earlier versions' line search from the grid's best cell (whose path through a kink or across a
// ridge may end in a minimum that Newton's steps do not reach; Newton's method finishes from
// there), and a step function's limit, towards which a steep function's cost may keep falling
// ever more slowly.
void search_everywhere(const Model& m, const LevelRange& range, StartGrid& g, bool steep, Searches& searches) {
  evaluate_grid(m, g);
  std::array<std::array<double, 4>, 4> starts{};
  const int minima = grid_minima(g, starts);
  for (int i = 0; i < minima; ++i) searches.from(starts[i]);
  const int columns = slope_column_starts(g, starts);
  for (int j = 0; j < columns; ++j) searches.from(starts[j]);
  for (const auto& c : canonical_starts(m, g)) searches.from(c);
  std::array<double, 4> searched{};
  best_cell(g, searched.data());
  (void)line_search_minimise(m, range, g, false, searched.data());
  searches.from(searched);
  const core::FamilyTraits& t = core::traits(m.family);
  if (t.width || t.exponent) {
    if (steep) searches.from(steep_limit(m, searches.where()));
    searches.from(steepest_cell(m, g));
  }
}

}  // namespace

NewtonSummary minimise_cold(const Model& m, const LevelRange& range, StartGrid& g, Eigen::Vector4d& w) {
  Searches searches(m);
  std::array<double, 4> first = {0.0, 0.0, 0.0, g.fourth};
  if (!data_start(m, first.data())) {
    evaluate_grid(m, g);
    best_cell(g, first.data());
  }
  searches.from(first);
  double natural[4];
  natural_of_search(m, searches.where(), natural);
  const bool steep = is_steep(m, natural);
  if (doubtful(m, range, searches.best(), natural, steep)) search_everywhere(m, range, g, steep, searches);
  w = searches.where();
  return searches.best();
}

ceres::GradientProblemSolver::Summary line_search_minimise(const Model& m, const LevelRange& range, const StartGrid& g, bool refit,
                                                           double u[4]) {
  ceres::GradientProblem problem(new ceres::AutoDiffFirstOrderFunction<Model, 4>(new Model(m)));
  const ceres::GradientProblemSolver::Options options = solver_options();
  ceres::GradientProblemSolver::Summary summary;
  ceres::Solve(options, problem, u, &summary);
  if (refit || (summary.IsSolutionUsable() && !suspicious(m, range, u))) return summary;
  for (auto v : canonical_starts(m, g)) {
    ceres::GradientProblemSolver::Summary other;
    ceres::Solve(options, problem, v.data(), &other);
    if (other.IsSolutionUsable() && (!summary.IsSolutionUsable() || other.final_cost < summary.final_cost)) {
      std::copy(v.begin(), v.end(), u);
      summary = other;
    }
  }
  return summary;
}

}  // namespace ballistic::analysis::detail
