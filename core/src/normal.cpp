#include "ballistic/core/normal.h"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "ballistic/core/psychometric.h"

namespace ballistic::core {

double normal_cdf(double z) { return standard_normal_cdf(z); }

double normal_quantile(double p) {
  if (!(p > 0.0 && p < 1.0)) throw std::domain_error("normal_quantile: p must lie in (0, 1)");
  // Acklam's rational approximation, then two Halley steps on Phi(x) - p.
  static const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02, -2.759285104469687e+02,
                             1.383577518672690e+02, -3.066479806614716e+01, 2.506628277459239e+00};
  static const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                             6.680131188771972e+01, -1.328068155288572e+01};
  static const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                             -2.549732539343734e+00, 4.374664141464968e+00, 2.938163982698783e+00};
  static const double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                             3.754408661907416e+00};
  const auto tail = [&](double q) {
    return (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) / ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  };
  const double low = 0.02425;
  double x;
  if (p < low) {
    x = tail(std::sqrt(-2 * std::log(p)));
  } else if (p <= 1 - low) {
    const double q = p - 0.5, r = q * q;
    x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
        (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
  } else {
    x = -tail(std::sqrt(-2 * std::log(1 - p)));
  }
  for (int i = 0; i < 2; ++i) {
    const double e = normal_cdf(x) - p;
    const double u = e * std::sqrt(2 * std::numbers::pi) * std::exp(0.5 * x * x);
    x -= u / (1 + 0.5 * x * u);
  }
  return x;
}

namespace {

// Student's t CDF for integer df, by the closed forms of Abramowitz & Stegun 26.7.3-4 (theta =
// atan(t / sqrt(df)); A = P(|T| <= |t|) is a finite sum in cos(theta)).
double student_t_cdf(double t, int df) {
  const double theta = std::atan(std::abs(t) / std::sqrt(static_cast<double>(df)));
  const double s = std::sin(theta), c2 = std::cos(theta) * std::cos(theta);
  double a;
  if (df % 2 == 0) {
    double term = 1, sum = 1;
    for (int k = 2; k <= df - 2; k += 2) { term *= c2 * (k - 1) / k; sum += term; }
    a = s * sum;
  } else {
    double term = std::cos(theta), sum = df > 1 ? term : 0;
    for (int k = 3; k <= df - 2; k += 2) { term *= c2 * (k - 1) / k; sum += term; }
    a = 2 / std::numbers::pi * (theta + s * sum);
  }
  return t >= 0 ? 0.5 + 0.5 * a : 0.5 - 0.5 * a;
}

double student_t_pdf(double t, int df) {
  const double n = df;
  return std::exp(std::lgamma((n + 1) / 2) - std::lgamma(n / 2) - 0.5 * std::log(n * std::numbers::pi) -
                  (n + 1) / 2 * std::log1p(t * t / n));
}

}  // namespace

double student_t_quantile(double p, int df) {
  if (!(p > 0.0 && p < 1.0) || df < 1) throw std::domain_error("student_t_quantile: p must lie in (0, 1) and df be at least 1");
  if (df == 1) return std::tan(std::numbers::pi * (p - 0.5));
  if (df == 2) return (2 * p - 1) / std::sqrt(2 * p * (1 - p));
  // The Cornish-Fisher start (Abramowitz & Stegun 26.7.5), then Newton on the exact CDF.
  const double z = normal_quantile(p), z2 = z * z, n = df;
  double t = z + (z2 + 1) * z / (4 * n) + ((5 * z2 + 16) * z2 + 3) * z / (96 * n * n);
  if (df > 100000) return t;  // the CDF's sum would be long; the expansion is exact to 1e-12 here
  for (int i = 0; i < 50; ++i) {
    const double step = (student_t_cdf(t, df) - p) / student_t_pdf(t, df);
    t -= step;
    if (std::abs(step) < 1e-12 * std::max(1.0, std::abs(t))) break;
  }
  return t;
}

}  // namespace ballistic::core
