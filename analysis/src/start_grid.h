// The coarse grid of starts a cold fit searches when it must, and the starts drawn from it.
// Internal to the analysis library.
#pragma once

#include <array>

#include "likelihood_model.h"

namespace ballistic::analysis::detail {

// The coarse grid of starting points: threshold parameters across the levels, and exponents,
// widths or intercepts typical of the family (unconstrained coordinates). Fixed-size: a refit
// that searches it allocates nothing.
struct StartGrid {
  std::array<double, 7> alphas{};
  std::array<double, 4> betas{};
  int beta_count = 0;
  double fourth = 0;  // the guess rate or criterion from the response rate at the lowest level
  std::array<std::array<double, 4>, 7> cost{};  // of each cell, once evaluate_grid has run
  bool evaluated = false;
};

// The grid for these data (its cells not yet evaluated).
StartGrid start_grid(const Data& data, const FitOptions& o, const Model& m, const LevelRange& range);

// The cost of every cell (lambda mid-range, the fourth from the lowest level); once.
void evaluate_grid(const Model& m, StartGrid& g);

// Cell (i, j) as a start in unconstrained coordinates.
std::array<double, 4> cell_start(const StartGrid& g, int i, int j);

// The evaluated grid's best cell into u.
void best_cell(const StartGrid& g, double u[4]);

// The start of the earlier versions' fits: the grid's best cell (evaluating the grid), or an
// earlier fit's parameters (a refit).
void starting_point(const Model& m, const FitOptions& o, StartGrid& g, const FitResult* start, double u[4]);

// The evaluated grid's local minima (cells below each neighbour along threshold and slope), lowest
// first; at most starts.size(); returns how many.
int grid_minima(const StartGrid& g, std::array<std::array<double, 4>, 4>& starts);

// For each of the evaluated grid's slopes, the cell of lowest cost along the thresholds; returns
// how many.
int slope_column_starts(const StartGrid& g, std::array<std::array<double, 4>, 4>& starts);

// The grid's thresholds at the steepest slope of the box (lambda mid-range): the one of lowest
// cost, a start towards a step function's minimum. Seven evaluations.
std::array<double, 4> steepest_cell(const Model& m, const StartGrid& g);

// The two canonical starts a degenerate-looking solution is checked against: mid and high
// threshold, unit exponent (log 1) or no intercept.
std::array<std::array<double, 4>, 2> canonical_starts(const Model& m, const StartGrid& g);

}  // namespace ballistic::analysis::detail
