// The fits and refits of earlier versions, kept as the reference the tests check the fast ones against.
// Internal to the analysis library.
#pragma once

#include "ballistic/analysis/bootstrap.h"
#include "ballistic/analysis/fit.h"

namespace ballistic::analysis::detail {

// fit() as it was: Ceres' L-BFGS line search from the grid's best cell (and the canonical starts
// for a degenerate-looking solution), with the same standard errors.
FitResult line_search_fit(const Data& data, const FitOptions& options);

// refit() as it was: Ceres' L-BFGS line search from the earlier fit, from an identity curvature.
FitResult line_search_refit(const Data& data, const FitOptions& options, const FitResult& start);

// bootstrap() with line_search_refit for its refits: the same samples, the same intervals.
BootstrapResult line_search_bootstrap(const Data& data, const FitOptions& options, const FitResult& fitted,
                                      const BootstrapOptions& b);

}  // namespace ballistic::analysis::detail
