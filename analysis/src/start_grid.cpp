#include "start_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "ballistic/core/normal.h"

namespace ballistic::analysis::detail {

using core::normal_quantile;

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

void evaluate_grid(const Model& m, StartGrid& g) {
  if (g.evaluated) return;
  for (int i = 0; i < 7; ++i)
    for (int j = 0; j < g.beta_count; ++j) {
      const double u[4] = {g.alphas[i], g.betas[j], 0.0, g.fourth};
      g.cost[i][j] = std::numeric_limits<double>::infinity();
      m(u, &g.cost[i][j]);
    }
  g.evaluated = true;
}

std::array<double, 4> cell_start(const StartGrid& g, int i, int j) { return {g.alphas[i], g.betas[j], 0.0, g.fourth}; }

void best_cell(const StartGrid& g, double u[4]) {
  double best = std::numeric_limits<double>::infinity();
  int best_i = 3, best_j = 1;
  for (int i = 0; i < 7; ++i)
    for (int j = 0; j < g.beta_count; ++j)
      if (g.cost[i][j] < best) { best = g.cost[i][j]; best_i = i; best_j = j; }
  const std::array<double, 4> cell = cell_start(g, best_i, best_j);
  std::copy(cell.begin(), cell.end(), u);
}

void starting_point(const Model& m, const FitOptions& o, StartGrid& g, const FitResult* start, double u[4]) {
  u[2] = 0.0;  // lambda in the middle of its range
  u[3] = g.fourth;
  if (start) {
    to_unconstrained(m, o, *start, u);
    return;
  }
  evaluate_grid(m, g);
  best_cell(g, u);
}

int grid_minima(const StartGrid& g, std::array<std::array<double, 4>, 4>& starts) {
  std::array<std::pair<double, int>, 28> minima{};
  int count = 0;
  for (int i = 0; i < 7; ++i)
    for (int j = 0; j < g.beta_count; ++j) {
      const double c = g.cost[i][j];
      if (!std::isfinite(c)) continue;
      const bool lowest = (i == 0 || c < g.cost[i - 1][j]) && (i == 6 || c <= g.cost[i + 1][j]) && (j == 0 || c < g.cost[i][j - 1]) &&
                          (j == g.beta_count - 1 || c <= g.cost[i][j + 1]);
      if (lowest) minima[count++] = {c, i * 4 + j};
    }
  std::sort(minima.begin(), minima.begin() + count);
  count = std::min<int>(count, starts.size());
  for (int k = 0; k < count; ++k) starts[k] = cell_start(g, minima[k].second / 4, minima[k].second % 4);
  return count;
}

std::array<double, 4> steepest_cell(const Model& m, const StartGrid& g) {
  const double slope = core::traits(m.family).width ? m.u_lo[1] : m.u_hi[1];
  std::array<double, 4> best = cell_start(g, 3, 0);
  best[1] = slope;
  double lowest = std::numeric_limits<double>::infinity();
  for (double a : g.alphas) {
    const std::array<double, 4> cell = {a, slope, 0.0, g.fourth};
    double c = std::numeric_limits<double>::infinity();
    m(cell.data(), &c);
    if (c < lowest) {
      lowest = c;
      best = cell;
    }
  }
  return best;
}

int slope_column_starts(const StartGrid& g, std::array<std::array<double, 4>, 4>& starts) {
  for (int j = 0; j < g.beta_count; ++j) {
    int lowest = 0;
    for (int i = 1; i < 7; ++i)
      if (g.cost[i][j] < g.cost[lowest][j]) lowest = i;
    starts[j] = cell_start(g, lowest, j);
  }
  return g.beta_count;
}

std::array<std::array<double, 4>, 2> canonical_starts(const Model& m, const StartGrid& g) {
  const double beta = core::traits(m.family).width ? g.betas[2] : 0.0, fourth = m.fourth_free ? g.fourth : 0.0;
  return {{{g.alphas[3], beta, 0.0, fourth}, {g.alphas[6], beta, 0.0, fourth}}};
}

}  // namespace ballistic::analysis::detail
