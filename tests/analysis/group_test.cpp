// The group fit: one sensitivity line for every participant, each with their own criterion.
#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "ballistic/analysis/fit.h"
#include "ballistic/analysis/group.h"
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
