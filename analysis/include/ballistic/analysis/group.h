// A group's threshold from one fit to every participant's trials at once: one sensitivity
// function shared by all, and in yes/no each participant's own criterion. Averaging thresholds
// fitted one participant at a time is biased when each has a few hundred trials (a threshold
// is a ratio of noisy parameters), and pooling every trial into one fit is biased when the
// criteria differ; this model is neither.
//
//   std::vector<Data> people = ...;  // each participant's test trials, and catch trials at level 0
//   FitOptions o;  o.task = Task::YesNo;
//   GroupThreshold g = group_threshold(people, o, {Family::SignalDetection, Family::SignalDetectionLinear},
//                                      Target::dprime(0.25));
//   // g.threshold, g.ci (jackknife over participants), g.design_se (what the design promised)
#pragma once

#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "ballistic/analysis/fit.h"

namespace ballistic::analysis {

struct GroupFit {
  // The shared function: family, alpha, beta, lambda; in yes/no its criterion is the
  // participants' mean (and gamma = Phi(-mean)), in 2AFC gamma is 0.5.
  FitResult shared;
  std::vector<double> criteria;  // yes/no: each participant's c, in input order; 2AFC: empty
  double loglik = 0;             // binomial log-likelihood over every participant, coefficients included
  bool converged = false;
  std::string message;           // why not, when not
};

// Fits one function of `options.family` with each participant's criterion free (yes/no) by
// maximum likelihood, from the fit of every trial pooled. Yes/no needs an sdt family (d' is
// then criterion-free). Throws std::invalid_argument for fewer than two participants, a
// psychometric family in yes/no, or pooled data that cannot be fitted.
GroupFit fit_group(const std::vector<Data>& participants, const FitOptions& options);

struct GroupThreshold {
  GroupFit fit;                   // of the family of highest likelihood
  double threshold = NAN;         // the level where the shared function reaches the target
  // Jackknife over participants: the standard error from the n fits leaving one out, and the
  // interval threshold +- t(0.975, n - 1) se. It holds between-participant differences in
  // sensitivity that the model does not, so it is the one to report. NaN with fewer than three
  // participants or when a leave-one-out fit fails.
  double se = NAN;
  std::array<double, 2> ci{NAN, NAN};
  std::vector<double> leave_one_out;  // the n thresholds without participant i, in input order (empty when se is NaN)
  // The standard error the design promised: the delta method on the expected (Fisher)
  // information of the trials as placed, at the fitted parameters, were the model true (NaN
  // when that information is singular).
  double design_se = NAN;
  int participants = 0;
};

// The group threshold at `target` of the family in `families` of highest likelihood among
// those that converge and reach it. Throws std::invalid_argument when none does (or as
// fit_group).
GroupThreshold group_threshold(const std::vector<Data>& participants, FitOptions options, const std::vector<core::Family>& families,
                               const Target& target);

// The ratio b / a of two group thresholds (magnitudes) with its jackknife interval over
// participants: `a_without[i]` and `b_without[i]` are the thresholds without participant i (a
// participant in one condition only has the other's full estimate there). The interval is
// exp(log ratio +- t(0.975, n - 1) se), so it holds the ratio; NaN when anything is missing.
struct ThresholdRatio {
  double ratio = NAN;
  double log_ratio = NAN, log_se = NAN;  // natural log
  std::array<double, 2> ci{NAN, NAN};
};
ThresholdRatio jackknife_ratio(double a, double b, const std::vector<double>& a_without, const std::vector<double>& b_without);

// The likelihood-ratio test that two conditions' group thresholds at `target` are equal, with
// each condition's slope, lapse rate and (yes/no) participants' criteria free, each in the
// family its group fit chose: twice the log-likelihood of the two fits over that of the best
// pair whose thresholds are one, against chi-squared(1). For families whose level is a scale
// (sdt, sdt-linear, weibull); ok = false with a message otherwise or when the fit fails.
struct EqualThresholdTest {
  bool ok = false;
  double lr = NAN;      // >= 0
  double p = NAN;       // chi-squared(1) survival at lr
  double common = NAN;  // the shared threshold under the null
  std::string message;
};
EqualThresholdTest equal_threshold_test(const std::vector<Data>& a, const GroupThreshold& ga, const std::vector<Data>& b,
                                        const GroupThreshold& gb, const FitOptions& options, const Target& target);

}  // namespace ballistic::analysis
