// Signal-detection sensitivity (Macmillan & Creelman), as the paper's section 4 uses it, and
// its regressions and thresholds (Tables 1 and 2).
#pragma once

#include <array>
#include <vector>

namespace ballistic::analysis {

// Corrections for hit or false-alarm rates of 0 or 1, where z() is infinite:
// LogLinear (Hautus 1995): (k + 0.5) / (n + 1) for every rate;
// HalfCount (Macmillan & Kaplan 1985): 0 -> 1/(2n), 1 -> 1 - 1/(2n), others unchanged.
enum class RateCorrection { None, LogLinear, HalfCount };

// d' = z(H) - z(F) from rates in (0, 1). Throws std::domain_error for 0 or 1.
double dprime_yes_no(double hit_rate, double false_alarm_rate);
// From counts, with a correction (default log-linear). Throws std::invalid_argument for bad counts.
double dprime_yes_no(double hits, double signal_trials, double false_alarms, double noise_trials,
                     RateCorrection correction = RateCorrection::LogLinear);
// Two-interval forced choice: d' = sqrt 2 z(Pc).
double dprime_2afc(double proportion_correct);

// Counts of ratings 0..9 (0: most confident an error is present, 9: most confident there is none)
// on motions with errors (signal) and without (noise), and the yes/no classification of each.
struct RatingData {
  std::array<double, 10> signal{}, noise{};
  double signal_yes = 0, signal_n = 0, noise_yes = 0, noise_n = 0;  // "error" responses
};

struct RocFit {
  double mu = 0, sigma = 1;  // signal distribution N(mu, sigma) against noise N(0, 1)
  double d_a = 0;            // mu * sqrt(2 / (1 + sigma^2)), the sensitivity reported
  // Its standard error: from the likelihood's curvature at the fit (the inverse observed
  // information, by the delta method), or the yes/no d''s binomial one for the fallback.
  double d_a_se = 0;
  bool from_ratings = false; // false: the ratings were degenerate and the yes/no d' is used
  int points = 0;            // interior ROC points used
};

// Maximum-likelihood binormal ROC fitted to the ratings (Dorfman & Alf; Macmillan & Creelman
// ch. 3). Ratings that give fewer than two interior ROC points (a participant who marked only
// 0s and 9s), or a fit that fails, fall back to the yes/no classification, as the paper does.
// Over 400 simulated data sets of 500 signal and 500 noise ratings the mean d_a lies within 0.03
// of the planted d' (0.5, 1, 2) and the mean d_a_se within 20 % of the fits' spread (test).
RocFit sensitivity_from_ratings(const RatingData& data);

struct Line { double intercept = 0, slope = 0; };
// Ordinary least squares of d' on |E| over the given points plus the origin (0, 0), as Table 1.
Line regression_with_origin(const std::vector<double>& error, const std::vector<double>& dprime);
// The |E| where the line reaches `dprime` (Table 2 uses 0.25). Throws for a non-positive slope.
double magnitude_at(const Line& line, double dprime);

}  // namespace ballistic::analysis
