// The standard normal distribution, to double precision.
#pragma once

namespace ballistic::core {

// Phi(z) = P(Z <= z) for a standard normal Z.
double normal_cdf(double z);
// Phi^-1(p) for p in (0, 1); throws std::domain_error outside. Relative error below 1e-15.
double normal_quantile(double p);

}  // namespace ballistic::core
