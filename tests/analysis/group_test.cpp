// The group fit: one sensitivity line for every participant, each with their own criterion.
#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "ballistic/analysis/fit.h"
#include "ballistic/analysis/group.h"
#include "ballistic/analysis/summaries.h"
#include "ballistic/core/normal.h"
#include "ballistic/core/random.h"
#include "support.h"

using namespace ballistic::analysis;
using namespace ballistic::core;

namespace {

// A yes/no observer on the line d' = a + b |E| (E > 0; 0 for a catch trial) with criterion c.
struct Person {
  double a, b, c;
  double p(double e) const { return normal_cdf((e > 0 ? std::max(0.0, a + b * e) : 0.0) - c); }
};

// One participant's trials: `tests` at levels spread around the threshold (as a staircase
// leaves them) and `catches` at level 0.
Data trials(const Person& who, double threshold, int tests, int catches, std::mt19937_64& rng) {
  std::vector<double> level;
  std::vector<int> response;
  std::normal_distribution<double> around(threshold, 0.5 * threshold);
  for (int i = 0; i < tests + catches; ++i) {
    const double e = i < tests ? std::max(0.01, around(rng)) : 0.0;
    level.push_back(e);
    response.push_back(uniform_unit(rng) < who.p(e) ? 1 : 0);
  }
  return Data::trials(level, response);
}

// The binomial log-likelihood of every participant's data under one line and their criteria,
// computed here from the model's definition (coefficients left out).
double loglik(const std::vector<Data>& people, double a, double b, const std::vector<double>& c) {
  double sum = 0;
  for (std::size_t i = 0; i < people.size(); ++i) {
    const Person who{a, b, c[i]};
    for (std::size_t j = 0; j < people[i].level.size(); ++j) {
      const double p = who.p(people[i].level[j]);
      sum += people[i].k[j] * std::log(p) + (people[i].n[j] - people[i].k[j]) * std::log(1 - p);
    }
  }
  return sum;
}

FitOptions yes_no_line() {
  FitOptions o;
  o.family = Family::SignalDetectionLinear;
  o.task = Task::YesNo;
  o.lambda_max = 0;  // no lapses: the observers here have none
  return o;
}

// Twelve participants of a study: criteria spread by `criterion_spread`, slopes by 15 % (log).
std::vector<Data> study(double a, double b, double criterion_spread, std::mt19937_64& rng) {
  std::normal_distribution<double> z;
  std::vector<Data> people;
  const double threshold = (kPaperTargetDprime - a) / b;
  for (int i = 0; i < 12; ++i) {
    const Person who{a, b * std::exp(0.15 * z(rng)), 0.5 + criterion_spread * z(rng)};
    people.push_back(trials(who, threshold, 200, 340, rng));
  }
  return people;
}

}  // namespace

TEST(Group, TheFitIsTheMaximumOfTheLikelihood) {
  std::mt19937_64 rng(11);
  const std::vector<Data> people = study(0.05, 1.52, 0.3, rng);
  const GroupFit g = fit_group(people, yes_no_line());
  ASSERT_TRUE(g.converged) << g.message;
  ASSERT_EQ(g.criteria.size(), people.size());
  const double a = g.shared.params.beta, b = 1 / g.shared.params.alpha;  // sdt-linear: intercept beta, slope 1 / alpha
  const double best = loglik(people, a, b, g.criteria);
  const double h = 1e-3;
  EXPECT_LT(loglik(people, a + h, b, g.criteria), best);
  EXPECT_LT(loglik(people, a - h, b, g.criteria), best);
  EXPECT_LT(loglik(people, a, b * (1 + h), g.criteria), best);
  EXPECT_LT(loglik(people, a, b * (1 - h), g.criteria), best);
  for (std::size_t i = 0; i < people.size(); ++i)
    for (double step : {h, -h}) {
      std::vector<double> c = g.criteria;
      c[i] += step;
      EXPECT_LT(loglik(people, a, b, c), best) << "participant " << i;
    }
}

// Forty studies of twelve participants whose criteria differ: the group threshold is unbiased,
// its jackknife interval covers the truth as 95 % intervals do, and the design's standard error
// is the spread between studies; pooling every trial into one fit, as if from one person, is
// biased by the spread of criteria.
TEST(Group, ThresholdIsUnbiasedAndCoveredWhenCriteriaDiffer) {
  BALLISTIC_HEAVY_TEST();
  const double a = 0.05, b = 1.52, truth = (0.25 - a) / b;  // Table 1's H_decel line
  std::mt19937_64 rng(2003);
  const int studies = 40;
  std::vector<double> group, pooled_fit;
  double design = 0;
  int covered = 0;
  for (int s = 0; s < studies; ++s) {
    const std::vector<Data> people = study(a, b, 0.5, rng);
    const GroupThreshold g = group_threshold(people, yes_no_line(), {Family::SignalDetectionLinear}, Target::dprime(0.25));
    group.push_back(g.threshold);
    covered += g.ci[0] <= truth && truth <= g.ci[1];
    design += g.design_se / studies;
    std::vector<double> level, k, n;
    for (const Data& d : people)
      for (std::size_t j = 0; j < d.level.size(); ++j) { level.push_back(d.level[j]); k.push_back(d.k[j]); n.push_back(d.n[j]); }
    pooled_fit.push_back(threshold(fit(Data::grouped(level, k, n), yes_no_line()), Target::dprime(0.25)));
  }
  const auto mean = [](const std::vector<double>& v) {
    double m = 0;
    for (double x : v) m += x / static_cast<double>(v.size());
    return m;
  };
  double ss = 0;
  for (double x : group) ss += (x - mean(group)) * (x - mean(group));
  const double sd = std::sqrt(ss / (studies - 1));
  std::sort(pooled_fit.begin(), pooled_fit.end());
  const double pooled_median = pooled_fit[studies / 2];
  std::printf("group: mean %.4f (truth %.4f), sd %.4f, design s.e. %.4f, covered %d/%d; pooled median %.4f\n", mean(group), truth, sd,
              design, covered, studies, pooled_median);
  EXPECT_NEAR(mean(group) / truth, 1.0, 0.05);
  EXPECT_GE(covered, 35);  // 87.5 %
  EXPECT_NEAR(design / sd, 1.0, 0.3);
  EXPECT_GT(pooled_median / truth, 1.05);  // pooled criteria flatten the hit-rate curve
}

TEST(Group, RefusesWhatItCannotFit) {
  std::mt19937_64 rng(3);
  const std::vector<Data> people = study(0.05, 1.52, 0.3, rng);
  EXPECT_THROW(fit_group({people.front()}, yes_no_line()), std::invalid_argument);  // one participant
  FitOptions weibull = yes_no_line();
  weibull.family = Family::Weibull;
  EXPECT_THROW(fit_group(people, weibull), std::invalid_argument);  // d' would depend on each guess rate
  EXPECT_THROW(group_threshold(people, yes_no_line(), {Family::SignalDetectionLinear}, Target::probability(0.5)), std::invalid_argument);
}

// The ratio's jackknife, against its closed form: pseudo-values of log(b/a) without each unit.
TEST(GroupRatio, JackknifeIntervalIsTheClosedFormAndHoldsTheRatio) {
  const std::vector<double> a_without = {1.0, 1.1, 0.9, 1.05}, b_without = {1.5, 1.6, 1.45, 1.5};
  const ThresholdRatio r = jackknife_ratio(1.0, 1.5, a_without, b_without);
  std::vector<double> logs;
  double mean = 0;
  for (std::size_t i = 0; i < 4; ++i) mean += (logs.emplace_back(std::log(b_without[i] / a_without[i]))) / 4;
  double ss = 0;
  for (double v : logs) ss += (v - mean) * (v - mean);
  const double se = std::sqrt(ss * 3 / 4);
  EXPECT_DOUBLE_EQ(r.ratio, 1.5);
  EXPECT_NEAR(r.log_se, se, 1e-12);
  const double t = 3.182446305284263;  // t(0.975, 3)
  EXPECT_NEAR(r.ci[0], 1.5 * std::exp(-t * se), 1e-9);
  EXPECT_NEAR(r.ci[1], 1.5 * std::exp(t * se), 1e-9);
  EXPECT_TRUE(std::isnan(jackknife_ratio(1.0, 1.5, {1.0, 1.0}, {1.5, 1.5}).log_se));  // too few
  EXPECT_TRUE(std::isnan(jackknife_ratio(-1.0, 1.5, a_without, b_without).ratio));
}

// The test of equal thresholds: on groups whose thresholds are equal (different slopes) its p
// is about uniform, so p < 0.05 in about 5 % of 200 pairs of groups (binomial 99 % upper
// bound: 19); with the second group's thresholds 1.5 times the first's it finds them in most.
TEST(GroupRatio, EqualThresholdTestHoldsItsLevelAndFindsADifference) {
  BALLISTIC_HEAVY_TEST();
  std::mt19937_64 rng(17);
  const auto group = [&](double slope, double scale) {
    std::vector<Data> people;
    for (int i = 0; i < 6; ++i) {
      const double c = 0.5 + 0.2 * normal_quantile(std::clamp(uniform_unit(rng), 1e-9, 1 - 1e-9));
      const Person who{0.0, slope / scale, c};
      people.push_back(trials(who, 0.25 * scale / slope + 0.3 * scale, 120, 50, rng));
    }
    return people;
  };
  const Target target = Target::dprime(1.0);
  const auto p_of = [&](const std::vector<Data>& a, const std::vector<Data>& b) {
    const GroupThreshold ga = group_threshold(a, yes_no_line(), {Family::SignalDetectionLinear}, target);
    const GroupThreshold gb = group_threshold(b, yes_no_line(), {Family::SignalDetectionLinear}, target);
    const EqualThresholdTest t = equal_threshold_test(a, ga, b, gb, yes_no_line(), target);
    EXPECT_TRUE(t.ok) << t.message;
    if (t.ok) {
      EXPECT_GE(t.common, std::min(ga.threshold, gb.threshold) * 0.9);
    }
    return t.p;
  };
  int false_alarms = 0, found = 0;
  for (int i = 0; i < 200; ++i) false_alarms += p_of(group(2.5, 1.0), group(2.5, 1.0)) < 0.05;
  for (int i = 0; i < 40; ++i) found += p_of(group(2.5, 1.0), group(2.5, 1.5)) < 0.05;
  EXPECT_LE(false_alarms, 19);
  EXPECT_GE(found, 30);
}

// Flags: a NaN is "no estimate" alone; an estimate outside its interval, a slope at its bound
// and a threshold outside the levels tested are each said.
TEST(GroupRatio, EstimateFlagsSayWhatIsWrong) {
  EXPECT_EQ(estimate_flags(NAN, {0.1, 0.2}, true), std::vector<std::string>{"no estimate"});
  EXPECT_TRUE(estimate_flags(0.15, {0.1, 0.2}, false, {0.05, 0.9}).empty());
  EXPECT_EQ(estimate_flags(0.042, {0.189, 0.794}, false), std::vector<std::string>{"outside its interval"});
  EXPECT_EQ(estimate_flags(0.3, {NAN, NAN}, true), std::vector<std::string>{"slope at its bound"});
  EXPECT_EQ(estimate_flags(1.2, {1.0, 1.4}, false, {0.1, 0.9}), std::vector<std::string>{"outside the levels tested (0.1-0.9)"});
}

// A fit to responses that are all right at every level has nothing to set its slope: it lies
// at its bound, and one to data that rise gradually does not.
TEST(GroupRatio, SlopeAtBoundIsFound) {
  FitOptions o;
  o.task = Task::TwoInterval;
  o.family = Family::Weibull;
  const Data steep = Data::grouped({0.1, 0.2, 0.3, 0.4}, {10, 20, 20, 20}, {20, 20, 20, 20});
  EXPECT_TRUE(slope_at_bound(steep, o, fit(steep, o)));
  const Data gradual = Data::grouped({0.1, 0.2, 0.3, 0.4, 0.5}, {11, 13, 15, 17, 19}, {20, 20, 20, 20, 20});
  EXPECT_FALSE(slope_at_bound(gradual, o, fit(gradual, o)));
}
