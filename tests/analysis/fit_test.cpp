#include <cmath>
#include <random>

#include <fstream>
#include <sstream>
#include <gtest/gtest.h>

#include "ballistic/analysis/bootstrap.h"
#include "ballistic/analysis/data_tsv.h"
#include "ballistic/analysis/fit.h"
#include "ballistic/core/random.h"
#include "ballistic/core/normal.h"
#include "reference_fits.h"
#include "support.h"

using namespace ballistic::analysis;
using namespace ballistic::core;
using ballistic::core::normal_cdf;
using ballistic::core::normal_quantile;

namespace {

const std::vector<double> kLevels = {0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.6};

// Expected counts exactly psi(x) * n: noiseless data.
Data noiseless(Family f, Task t, Parameters p, double fourth, double n = 40) {
  std::vector<double> k, nn;
  for (double x : kLevels) {
    k.push_back(n * probability(f, t, p.alpha, p.beta, p.lambda, fourth, x));
    nn.push_back(n);
  }
  return Data::grouped(kLevels, k, nn);
}

Data simulated(Family f, Task t, Parameters p, double fourth, int per_level, std::mt19937_64& rng) {
  std::vector<double> k, n;
  for (double x : kLevels) {
    const double prob = probability(f, t, p.alpha, p.beta, p.lambda, fourth, x);
    int hits = 0;
    for (int i = 0; i < per_level; ++i) hits += ballistic::core::uniform_unit(rng) < prob;
    k.push_back(hits);
    n.push_back(per_level);
  }
  return Data::grouped(kLevels, k, n);
}

}  // namespace

TEST(Fit, NoiselessDataGivesBackTheParameters) {
  struct Case { Family f; Task t; Parameters p; double fourth; };
  const Case cases[] = {
      {Family::CumulativeNormal, Task::TwoInterval, {0.2, 0.08, 0.0, 0.5}, 0.5},
      {Family::Logistic, Task::TwoInterval, {0.25, 0.05, 0.03, 0.5}, 0.5},
      {Family::Weibull, Task::TwoInterval, {0.2, 2.5, 0.02, 0.5}, 0.5},
      {Family::Gumbel, Task::TwoInterval, {0.25, 0.06, 0.02, 0.5}, 0.5},
      {Family::Gumbel, Task::YesNo, {0.2, 0.05, 0.03, 0.1}, 0.1},
      {Family::SignalDetection, Task::TwoInterval, {0.1, 1.2, 0.0, 0.5}, 0.0},
      {Family::CumulativeNormal, Task::YesNo, {0.25, 0.1, 0.02, 0.12}, 0.12},
      {Family::SignalDetection, Task::YesNo, {0.15, 1.0, 0.0, 0.0}, 1.1},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(std::string(family_name(c.f)) + " " + std::string(task_name(c.t)));
    FitOptions o;
    o.family = c.f;
    o.task = c.t;
    const FitResult r = fit(noiseless(c.f, c.t, c.p, c.fourth), o);
    EXPECT_TRUE(r.converged) << r.message;
    EXPECT_NEAR(r.params.alpha / c.p.alpha, 1.0, 1e-4);
    EXPECT_NEAR(r.params.beta / c.p.beta, 1.0, 1e-4);
    EXPECT_NEAR(r.params.lambda, c.p.lambda, 1e-4);
    if (c.t == Task::YesNo && c.f != Family::SignalDetection) {
      EXPECT_NEAR(r.params.gamma, c.p.gamma, 1e-4);
    }
    if (c.f == Family::SignalDetection && c.t == Task::YesNo) {
      EXPECT_NEAR(r.criterion, c.fourth, 1e-4);
    }
    EXPECT_NEAR(r.deviance, 0.0, 1e-6);
    EXPECT_GT(r.se.alpha, 0.0);
  }
}

TEST(Fit, ThresholdsInvertTheFunction) {
  FitResult r;
  r.family = Family::CumulativeNormal;
  r.task = Task::TwoInterval;
  r.params = {0.3, 0.1, 0.02, 0.5};
  const double t = threshold(r, Target::probability(0.75));
  EXPECT_NEAR(r.probability(t), 0.75, 1e-12);
  // d' target in 2AFC: Pc = Phi(d'/sqrt 2) of the lapse-free function.
  const double td = threshold(r, Target::dprime(1.0));
  EXPECT_NEAR(0.5 + 0.5 * normal_cdf((td - 0.3) / 0.1), normal_cdf(1 / std::sqrt(2.0)), 1e-12);
  // Gumbel: F = 1 - exp(-exp((x - alpha) / beta)) is 1 - 1/e at x = alpha, whatever beta.
  r.family = Family::Gumbel;
  const double f_at_alpha = 1 - std::exp(-1.0);
  EXPECT_NEAR(threshold(r, Target::probability(0.5 + 0.48 * f_at_alpha)), 0.3, 1e-12);
  EXPECT_NEAR(r.probability(threshold(r, Target::probability(0.9))), 0.9, 1e-12);
  r.family = Family::SignalDetection;
  r.params = {0.1, 1.0, 0.0, 0.5};
  EXPECT_NEAR(threshold(r, Target::dprime(0.25)), 0.025, 1e-12);
  EXPECT_THROW(threshold(r, Target::probability(0.3)), std::domain_error);
}

// Honest intervals on simulated data sets, judged by the binomial: a coverage count of N data
// sets has a Monte Carlo s.e. of sqrt(N c (1 - c)), about 9 at N = 1000 and c = 0.92, so a floor
// set at one seed's count says nothing. Each test states the interval's nominal level and the
// coverage the method reaches (percentile intervals fall short of nominal at 203 trials),
// measured on 5000 other data sets (seeds 1-5000, the tests' own start at 100000), and asserts
// the count is at least that rate's binomial 1 % lower quantile and at most nominal's 99.9 %
// quantile.
namespace {

// The smallest k with P(Binomial(n, p) <= k) >= q.
int binomial_quantile(int n, double p, double q) {
  double cdf = 0;
  for (int k = 0; k <= n; ++k) {
    cdf += std::exp(std::lgamma(n + 1.0) - std::lgamma(k + 1.0) - std::lgamma(n - k + 1.0) + k * std::log(p) + (n - k) * std::log1p(-p));
    if (cdf >= q) return k;
  }
  return n;
}

// The rates measured by coverage(..., 5000, 1) with the tests' designs (fit by L-BFGS, 1000-sample
// percentile bootstraps): 2AFC 4491 / 5000, yes/no 4659 / 5000 (s.e. 0.004 each).
constexpr double kTwoIntervalRate = 4491.0 / 5000, kYesNoRate = 4659.0 / 5000;

struct Coverage {
  int covered = 0, sets = 0;
  double median_ratio = 0;  // median fitted threshold / true threshold
};

using BootstrapFunction = BootstrapResult (*)(const Data&, const FitOptions&, const FitResult&, const BootstrapOptions&);

using FitFunction = FitResult (*)(const Data&, const FitOptions&);

// Each data set's fit by `fit_with` and its bootstrap by `run`; covered_sets and deviances, when
// given, receive each set's coverage and fit deviance.
Coverage coverage(Task task, Family family, Parameters truth, double fourth, Target target, double true_threshold, int sets,
                  std::uint64_t first_seed, BootstrapFunction run = bootstrap, std::vector<int>* covered_sets = nullptr,
                  FitFunction fit_with = fit, std::vector<double>* deviances = nullptr) {
  Coverage c;
  c.sets = sets;
  std::vector<double> fitted;
  FitOptions o;
  o.family = family;
  o.task = task;
  BootstrapOptions b;
  b.samples = 1000;
  b.target = target;
  b.level = 0.95;
  for (int s = 0; s < sets; ++s) {
    std::mt19937_64 rng(derive_seed(first_seed + s, {1}));
    const Data d = simulated(family, task, truth, fourth, 200 / 7 + 1, rng);  // 203 trials, 7 levels
    const FitResult r = fit_with(d, o);
    if (deviances) deviances->push_back(r.deviance);
    b.seed = first_seed + s;
    const BootstrapResult br = run(d, o, r, b);
    const bool in = br.threshold_ci[0] <= true_threshold && true_threshold <= br.threshold_ci[1];
    c.covered += in;
    if (covered_sets) covered_sets->push_back(in);
    fitted.push_back(br.threshold);
  }
  std::sort(fitted.begin(), fitted.end());
  c.median_ratio = fitted[sets / 2] / true_threshold;
  return c;
}

void expect_coverage(const Coverage& c, double measured_rate) {
  const int floor = binomial_quantile(c.sets, measured_rate, 0.01), ceiling = binomial_quantile(c.sets, 0.95, 0.999);
  std::printf("coverage %d / %d (floor %d from a measured %.4f; ceiling %d), median threshold / true %.4f\n", c.covered, c.sets,
              floor, measured_rate, ceiling, c.median_ratio);
  EXPECT_GE(c.covered, floor);
  EXPECT_LE(c.covered, ceiling);
  EXPECT_NEAR(c.median_ratio, 1.0, 0.03);
}

}  // namespace

TEST(BinomialQuantile, MatchesClosedForms) {
  // Binomial(10, 0.5): P(X <= 1) = 11 / 1024 = 0.0107, P(X <= 0) = 1 / 1024.
  EXPECT_EQ(binomial_quantile(10, 0.5, 0.01), 1);
  EXPECT_EQ(binomial_quantile(10, 0.5, 0.0009), 0);
  EXPECT_EQ(binomial_quantile(10, 0.5, 0.5), 5);
  // The normal approximation at n = 1000, p = 0.9: 900 - 2.326 * 9.49 = 877.9.
  EXPECT_NEAR(binomial_quantile(1000, 0.9, 0.01), 878, 1);
}

TEST(Bootstrap, TwoIntervalCoverage) {
  BALLISTIC_HEAVY_TEST();
  const Parameters truth{0.25, 0.1, 0.0, 0.5};
  // 75 % correct: (0.75 - 0.5) / 0.5 = Phi((x - alpha) / beta) = 0.5, so x = alpha.
  expect_coverage(coverage(Task::TwoInterval, Family::CumulativeNormal, truth, 0.5, Target::probability(0.75), 0.25, 1000, 100000),
                  kTwoIntervalRate);
}

TEST(Bootstrap, YesNoCoverageWithFreeGuessRate) {
  BALLISTIC_HEAVY_TEST();
  const Parameters truth{0.25, 0.1, 0.0, 0.1};
  // 55 % yes: F = (0.55 - 0.1) / 0.9 = 0.5 at x = alpha.
  expect_coverage(coverage(Task::YesNo, Family::CumulativeNormal, truth, 0.1, Target::probability(0.55), 0.25, 1000, 100000),
                  kYesNoRate);
}

// The fits and fast refits against the line-search fits and refits they replaced, on the same
// 1000 data sets and the same bootstrap samples: the two coverages agree within 2 Monte Carlo
// s.e. of a count, and the new fit's deviance is equal or lower on every data set (1e-9 relative).
namespace {
void expect_paired_coverage(Task task, Parameters truth, double fourth, Target target) {
  std::vector<int> fast_in, old_in;
  std::vector<double> fast_deviance, old_deviance;
  const Coverage fast =
      coverage(task, Family::CumulativeNormal, truth, fourth, target, 0.25, 1000, 200000, bootstrap, &fast_in, fit, &fast_deviance);
  const Coverage old = coverage(task, Family::CumulativeNormal, truth, fourth, target, 0.25, 1000, 200000,
                                ballistic::analysis::detail::line_search_bootstrap, &old_in, ballistic::analysis::detail::line_search_fit,
                                &old_deviance);
  int only_fast = 0, only_old = 0, lower = 0, higher = 0;
  for (std::size_t i = 0; i < fast_in.size(); ++i) {
    only_fast += fast_in[i] && !old_in[i];
    only_old += old_in[i] && !fast_in[i];
    const double tolerance = 1e-9 * std::max(1.0, old_deviance[i]);
    lower += fast_deviance[i] < old_deviance[i] - tolerance;
    higher += fast_deviance[i] > old_deviance[i] + tolerance;
  }
  const double c = old.covered / 1000.0, se = std::sqrt(1000 * c * (1 - c));
  std::printf("fast %d, line search %d of 1000 (s.e. %.1f); covered by one only: fast %d, line search %d; fit deviance lower on %d, higher on %d\n",
              fast.covered, old.covered, se, only_fast, only_old, lower, higher);
  EXPECT_LE(std::abs(fast.covered - old.covered), 2 * se);
  EXPECT_EQ(higher, 0);
}
}  // namespace

TEST(Bootstrap, FastRefitsCoverAsTheLineSearchDid) {
  BALLISTIC_HEAVY_TEST();
  expect_paired_coverage(Task::TwoInterval, {0.25, 0.1, 0.0, 0.5}, 0.5, Target::probability(0.75));
  expect_paired_coverage(Task::YesNo, {0.25, 0.1, 0.0, 0.1}, 0.1, Target::probability(0.55));
}

TEST(Bootstrap, IsReproducibleAndThreadIndependent) {
  std::mt19937_64 rng(5);
  const Data d = simulated(Family::CumulativeNormal, Task::TwoInterval, {0.25, 0.1, 0.0, 0.5}, 0.5, 30, rng);
  FitOptions o;
  const FitResult r = fit(d, o);
  BootstrapOptions b;
  b.samples = 100;
  b.threads = 1;
  const BootstrapResult one = bootstrap(d, o, r, b);
  b.threads = 2;
  const BootstrapResult two = bootstrap(d, o, r, b);
  EXPECT_EQ(one.threshold_ci, two.threshold_ci);
  EXPECT_EQ(one.deviance_p, two.deviance_p);
  EXPECT_GT(one.deviance_p, 0.0);
  EXPECT_LE(one.deviance_p, 1.0);
}

TEST(Fit, DegenerateDataIsRefusedOrBounded) {
  FitOptions o;
  // One level, no rows, bad counts: clear errors.
  EXPECT_THROW(fit(Data::grouped({0.2}, {10}, {20}), o), std::invalid_argument);
  EXPECT_THROW(fit(Data{}, o), std::invalid_argument);
  EXPECT_THROW(Data::grouped({0.1, 0.2}, {-1, 3}, {5, 5}), std::invalid_argument);
  EXPECT_THROW(Data::grouped({0.1, 0.2}, {6, 3}, {5, 5}), std::invalid_argument);
  EXPECT_THROW(Data::grouped({0.1, 0.2}, {1, 3}, {0, 5}), std::invalid_argument);
  EXPECT_THROW(Data::grouped({0.1, NAN}, {1, 3}, {5, 5}), std::invalid_argument);
  // All correct, all wrong: finite parameters, never NaN.
  for (double frac : {0.0, 1.0}) {
    std::vector<double> k, n;
    for (std::size_t i = 0; i < kLevels.size(); ++i) { k.push_back(frac * 20); n.push_back(20); }
    const FitResult r = fit(Data::grouped(kLevels, k, n), o);
    EXPECT_TRUE(std::isfinite(r.params.alpha) && std::isfinite(r.params.beta) && std::isfinite(r.params.lambda));
    EXPECT_TRUE(std::isfinite(r.loglik) && std::isfinite(r.deviance));
  }
  o.family = Family::Weibull;
  EXPECT_THROW(fit(Data::grouped({-0.1, 0.2}, {1, 3}, {5, 5}), o), std::invalid_argument);
}

TEST(Comparison, LikelihoodRatioKeepsItsSizeAndHasPower) {
  BALLISTIC_HEAVY_TEST();
  FitOptions o;
  o.lambda_max = 0.0;  // two free parameters: threshold and slope
  ComparisonOptions c;
  c.samples = 100;
  std::mt19937_64 rng(77);
  const Parameters base{0.25, 0.08, 0.0, 0.5}, harder{0.25 * 1.3, 0.08, 0.0, 0.5};
  int rejected_same = 0, rejected_different = 0;
  const int pairs = 200;
  for (int i = 0; i < pairs; ++i) {
    c.seed = i + 1;
    const Data a = simulated(Family::CumulativeNormal, Task::TwoInterval, base, 0.5, 29, rng);
    const Data b = simulated(Family::CumulativeNormal, Task::TwoInterval, base, 0.5, 29, rng);
    rejected_same += compare_conditions(a, b, o, c).p_monte_carlo < 0.05;
    if (i < 60) {
      const Data h = simulated(Family::CumulativeNormal, Task::TwoInterval, harder, 0.5, 29, rng);
      rejected_different += compare_conditions(a, h, o, c).p_monte_carlo < 0.05;
    }
  }
  std::printf("size %d / %d, power %d / 60\n", rejected_same, pairs, rejected_different);
  EXPECT_GE(rejected_same, 3);    // about 5 % of 200 = 10
  EXPECT_LE(rejected_same, 20);
  EXPECT_GT(rejected_different, 30);  // most pairs with a 30 % threshold difference
}

TEST(Comparison, ChiSquaredSurvival) {
  EXPECT_NEAR(chi_squared_sf(5.991464547, 2), 0.05, 1e-9);
  EXPECT_NEAR(chi_squared_sf(3.841458821, 1), 0.05, 1e-9);
  EXPECT_NEAR(chi_squared_sf(7.814727903, 3), 0.05, 1e-9);
  EXPECT_NEAR(chi_squared_sf(30.0, 3), 1.3800570312932e-06, 1e-12);
}

// The sign-flip test against counts of sign patterns: n equal differences reach their |mean|
// only with all signs alike (2 of 2^n); a zero mean is reached by every pattern; {3, 1, 1}
// (sum 5) only by +++ and --- (flipping any one leaves at most 3): 2 of 8.
TEST(Comparison, SignFlipCountsSignPatterns) {
  EXPECT_DOUBLE_EQ(sign_flip_p({1, 1, 1, 1}), 2.0 / 16);
  EXPECT_DOUBLE_EQ(sign_flip_p(std::vector<double>(10, 0.3)), 2.0 / 1024);
  EXPECT_DOUBLE_EQ(sign_flip_p({1, -1}), 1.0);
  EXPECT_DOUBLE_EQ(sign_flip_p({3, 1, 1}), 2.0 / 8);
  EXPECT_DOUBLE_EQ(sign_flip_p({1, 1, 0}), 4.0 / 8);  // the zero's sign does not matter: ties count
  EXPECT_DOUBLE_EQ(sign_flip_p({0.5, NAN, 0.5}), 2.0 / 4);  // NaN left out
  EXPECT_DOUBLE_EQ(sign_flip_p({0.7}), 1.0);
  // Beyond 20, sampled: 24 equal differences are reached by 2 of 2^24 patterns, so almost never.
  EXPECT_LT(sign_flip_p(std::vector<double>(24, 1.0)), 1e-4);
}

// 0, 1, ..., 100 shuffled, with NaNs and infinities among them: the central 90 % runs from 5 to
// 95, and the central 95 % from 2.5 to 97.5 (halfway between order statistics).
TEST(Bootstrap, PercentileIntervalsInterpolateFiniteValues) {
  std::vector<double> v;
  for (int i = 100; i >= 0; --i) v.push_back(i % 2 ? i : 100 - i);
  v.insert(v.begin() + 7, {NAN, INFINITY, -INFINITY});
  const Interval ninety = percentile_interval(v, 0.9), central = percentile_interval(v);
  EXPECT_NEAR(ninety[0], 5.0, 1e-12);
  EXPECT_NEAR(ninety[1], 95.0, 1e-12);
  EXPECT_NEAR(central[0], 2.5, 1e-12);
  EXPECT_NEAR(central[1], 97.5, 1e-12);
  EXPECT_TRUE(std::isnan(percentile_interval({1, 2, 3, 4, 5, 6, 7, 8, 9, NAN})[0]));  // 9 finite values
}

TEST(Bootstrap, ThresholdSamplesPairByIndex) {
  std::mt19937_64 rng(9);
  const Data d = simulated(Family::CumulativeNormal, Task::TwoInterval, {0.25, 0.1, 0.0, 0.5}, 0.5, 30, rng);
  FitOptions o;
  BootstrapOptions b;
  b.samples = 50;
  b.target = Target::probability(0.75);
  const BootstrapResult r = bootstrap(d, o, fit(d, o), b);
  ASSERT_EQ(r.threshold_samples.size(), 50u);
  EXPECT_EQ(std::count_if(r.threshold_samples.begin(), r.threshold_samples.end(), [](double t) { return std::isfinite(t); }), r.used);
  std::vector<double> finite;
  for (double t : r.threshold_samples)
    if (std::isfinite(t)) finite.push_back(t);
  EXPECT_GE(*std::max_element(finite.begin(), finite.end()), r.threshold_ci[1]);
  EXPECT_LE(*std::min_element(finite.begin(), finite.end()), r.threshold_ci[0]);
}

// fit_best against a known truth: yes/no counts expected from an SDT line with an intercept
// (d' = -0.25 + 2 |E|, criterion 0.5: P(yes) = Phi(d' - 0.5), Table 1's V_accel form) are fitted
// best by the line, whose threshold at d' = 0.25 is the closed form (0.25 + 0.25) / 2 = 0.25;
// the power law through the origin fits them worse; and the best fit's likelihood is at least
// every family's own.
TEST(Fit, BestFamilyIsTheOneOfHighestLikelihood) {
  std::vector<double> level = {0.0, 0.2, 0.4, 0.6, 0.8, 1.0}, k, n;
  for (double e : level) {
    const double d = e > 0 ? -0.25 + 2 * e : 0.0;  // the catch trials (E = 0) are noise: d' = 0
    n.push_back(4000);
    k.push_back(std::round(4000 * normal_cdf(d - 0.5)));
  }
  const Data data = Data::grouped(level, k, n);
  FitOptions o;
  o.task = Task::YesNo;
  o.lambda_max = 0.0;
  const std::vector<Family> families = {Family::SignalDetection, Family::SignalDetectionLinear, Family::CumulativeNormal,
                                        Family::Logistic, Family::Weibull};
  const FitResult best = fit_best(data, o, families);
  EXPECT_EQ(best.family, Family::SignalDetectionLinear);
  EXPECT_NEAR(threshold(best, Target::dprime(0.25)), 0.25, 0.01);
  for (Family f : families) {
    o.family = f;
    try {
      const FitResult own = fit(data, o);
      if (own.converged) { EXPECT_GE(best.loglik, own.loglik - 1e-9) << family_name(f); }
    } catch (const std::invalid_argument&) {
    }
  }
  o.family = Family::SignalDetection;
  EXPECT_LT(fit(data, o).loglik, best.loglik - 1.0);  // clearly worse
  EXPECT_THROW(fit_best(data, o, {}), std::invalid_argument);
}

// Data on which a yes/no logistic fit and its bootstrap once aborted the process inside Ceres
// (a NaN derivative at a finite value passed Ceres 2.1's isfinite): every family now fits them
// and bootstraps without dying, with finite parameters.
TEST(Fit, ANanDerivativeNeverAbortsTheFit) {
  std::ifstream in(ballistic::testing::test_data_dir() / "fits" / "yesno_logistic_nan_gradient.tsv");
  std::stringstream text;
  text << in.rdbuf();
  const Data d = parse_data_tsv(text.str(), "yesno_logistic_nan_gradient.tsv");
  for (Family f : {Family::Logistic, Family::CumulativeNormal, Family::Weibull, Family::SignalDetection, Family::SignalDetectionLinear}) {
    FitOptions o;
    o.family = f;
    o.task = Task::YesNo;
    const FitResult r = fit(d, o);
    EXPECT_TRUE(std::isfinite(r.params.alpha) && std::isfinite(r.params.beta) && std::isfinite(r.loglik)) << family_name(f);
    BootstrapOptions b;
    b.samples = 20;
    b.target = Target::probability(0.6);
    try {
      const BootstrapResult br = bootstrap(d, o, r, b);
      EXPECT_EQ(br.samples, 20) << family_name(f);
    } catch (const std::runtime_error&) {
      // fewer than 10 refits reached the target: an answer, not a crash
    }
  }
}

TEST(Fit, AgreesWithPsignifit) {
  // psignifit 2.5.6 (Debian's package, Hill & Wichmann's engine) on these data with a cumulative
  // Gaussian, 2AFC, lapse rate in [0, 0.05] printed alpha 0.176575, beta 0.0939039,
  // lambda 0.0125787 and deviance D = 1.9013.
  const Data d = Data::grouped({0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.6}, {15, 17, 21, 25, 28, 29, 30}, {30, 30, 30, 30, 30, 30, 30});
  FitOptions o;
  o.lambda_max = 0.05;
  const FitResult r = fit(d, o);
  EXPECT_TRUE(r.converged) << r.message;
  EXPECT_NEAR(r.params.alpha / 0.176575, 1.0, 0.005);
  EXPECT_NEAR(r.params.beta / 0.0939039, 1.0, 0.005);
  EXPECT_NEAR(r.params.lambda, 0.0125787, 3e-4);
  // At least as likely: our deviance is no larger than that of psignifit's parameters.
  double psignifit = 0;
  for (std::size_t i = 0; i < d.level.size(); ++i) {
    const double p = probability(Family::CumulativeNormal, Task::TwoInterval, 0.176575, 0.0939039, 0.0125787, 0.5, d.level[i]);
    const double k = d.k[i], n = d.n[i];
    if (k > 0) psignifit += 2 * k * std::log(k / (n * p));
    if (n - k > 0) psignifit += 2 * (n - k) * std::log((n - k) / (n * (1 - p)));
  }
  EXPECT_NEAR(psignifit, 1.9013, 1e-3);  // what psignifit printed
  EXPECT_LE(r.deviance, psignifit + 1e-9);
}

TEST(Data, LevelsThatDifferInTheirLastBitsAreOneLevel) {
  const double by_steps = 0.4 - 0.12 + 0.08;  // a staircase's way to 0.36
  ASSERT_NE(by_steps, 0.36);
  const Data d = Data::grouped({0.36, by_steps, 0.36 + 1e-6, 0.5}, {1, 2, 3, 4}, {5, 5, 5, 5});
  ASSERT_EQ(d.level.size(), 3u);
  EXPECT_EQ(d.k[0], 3);
  EXPECT_EQ(d.n[0], 10);
  EXPECT_DOUBLE_EQ(d.level[1], 0.36 + 1e-6);  // a real difference stays
  EXPECT_EQ(d.total(), 20);
}
