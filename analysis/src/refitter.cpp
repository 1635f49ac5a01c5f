#include "refitter.h"

#include <cmath>

#include "newton.h"

namespace ballistic::analysis::detail {

Refitter::Refitter(const Data& data, const FitOptions& options, const FitResult& fitted)
    : options_(options), steep_(rises_within_two_gaps(data, fitted)) {
  options_.family = fitted.family;
  range_ = level_range(data, options_);
  const Model m = make_model(data, options_, range_);
  double u[4] = {0, 0, 0, 0};
  to_unconstrained(m, options_, fitted, u);
  start_ = to_search(m, u);
}

FitResult Refitter::refit(const Data& sample) const {
  const Model m = make_model(sample, options_, range_);  // the sample's levels are the data's
  Eigen::Vector4d w = start_;
  NewtonSummary summary = minimise_newton(m, w);
  if (steep_) {  // a second search, from the sample's grid start as a fit of it would begin
    double u[4] = {0, 0, 0, 0};
    grid_start(sample, options_, m, range_, u);
    Eigen::Vector4d other = to_search(m, u);
    const NewtonSummary other_summary = minimise_newton(m, other);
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
