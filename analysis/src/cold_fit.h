// A fit from no earlier fit: Newton's method from the data's own line and, where its result
// looks doubtful, from every start the grid offers. Internal to the analysis library.
#pragma once

#include <Eigen/Core>
#include <ceres/gradient_problem_solver.h>

#include "likelihood_model.h"
#include "newton.h"
#include "start_grid.h"

namespace ballistic::analysis::detail {

// Minimises the negative log-likelihood by Newton's method (newton.h) from the data's own line
// (data_start.h), or the grid's best cell when the data draw none; w, in search coordinates, ends
// at the lowest minimum found. A result that looks doubtful (not converged; a step; a lapse or
// guess rate at a bound; a poor fit; a threshold far outside the levels or an extreme exponent;
// sdt-linear's kinks; both a lapse and a guess rate free, which trade against the slope) is
// searched again from the grid's local minima, its slopes' best cells, the canonical starts, the
// earlier versions' line search and a step function's limit.
NewtonSummary minimise_cold(const Model& m, const LevelRange& range, StartGrid& g, Eigen::Vector4d& w);

// The earlier versions' minimiser: Ceres' L-BFGS line search from u (kept where it ends), with
// the canonical starts for a degenerate-looking solution (not for a refit).
ceres::GradientProblemSolver::Summary line_search_minimise(const Model& m, const LevelRange& range, const StartGrid& g, bool refit,
                                                           double u[4]);

}  // namespace ballistic::analysis::detail
