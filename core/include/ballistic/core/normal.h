// The standard normal distribution, to double precision.
#pragma once

namespace ballistic::core {

// Phi(z) = P(Z <= z) for a standard normal Z.
double normal_cdf(double z);
// Phi^-1(p) for p in (0, 1); throws std::domain_error outside. Relative error below 1e-15.
double normal_quantile(double p);

// Student's t quantile: t with P(T <= t) = p for df degrees of freedom (df >= 1, p in (0, 1)),
// to about 1e-12 (closed forms for df 1 and 2; Newton on the exact CDF beyond). Throws
// std::domain_error.
double student_t_quantile(double p, int df);

}  // namespace ballistic::core
