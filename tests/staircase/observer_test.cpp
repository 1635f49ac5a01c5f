#include <cmath>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "ballistic/core/normal.h"
#include "ballistic/staircase/observer.h"
#include "support.h"

using namespace ballistic::staircase;
using namespace ballistic::core;
using namespace ballistic::testing;

TEST(Psychometric, FamiliesHaveTheirClosedForms) {
  const PsychometricFunction n{Family::CumulativeNormal, 0.5, 0.2, 0.5, 0.02};
  EXPECT_NEAR(n(0.5), 0.5 + 0.48 * 0.5, 1e-12);
  const PsychometricFunction l{Family::Logistic, 1.0, 0.5, 0.0, 0.0};
  EXPECT_NEAR(l(1.5), 1 / (1 + std::exp(-1.0)), 1e-12);
  const PsychometricFunction w{Family::Weibull, 2.0, 3.0, 0.5, 0.0};
  EXPECT_NEAR(w(2.0), 0.5 + 0.5 * (1 - std::exp(-1.0)), 1e-12);
  EXPECT_EQ(w(-1.0), 0.5);
}

namespace {
// Fraction of positive responses over n draws, and its binomial standard error.
std::pair<double, double> rate(const Observer& o, double level, int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  int k = 0;
  for (int i = 0; i < n; ++i) k += o.respond(level, rng).positive;
  const double p = static_cast<double>(k) / n;
  return {p, std::sqrt(std::max(p * (1 - p), 1e-4) / n)};
}
}  // namespace

TEST(SignalDetection, TwoIntervalAndYesNoRates) {
  SignalDetection s;
  s.alpha = 0.1;
  s.beta = 1.0;
  const Observer afc(s);
  EXPECT_NEAR(afc.probability(0.15), normal_cdf(1.5 / std::numbers::sqrt2), 1e-12);
  auto [p, se] = rate(afc, 0.15, 200000, 1);
  EXPECT_NEAR(p, normal_cdf(1.5 / std::numbers::sqrt2), 4 * se);
  s.task = Task::YesNo;
  s.criterion = 0.8;
  const Observer yn(s);
  std::tie(p, se) = rate(yn, 0.2, 200000, 2);  // d' = 2: hit rate Phi(2 - c)
  EXPECT_NEAR(p, normal_cdf(2.0 - 0.8), 4 * se);
  std::tie(p, se) = rate(yn, 0.0, 200000, 3);  // catch trials: false alarms Phi(-c)
  EXPECT_NEAR(p, normal_cdf(-0.8), 4 * se);
  EXPECT_NEAR(yn.probability(0.0), normal_cdf(-0.8), 1e-12);
  // d' = z(H) - z(F) recovers the planted sensitivity from the simulated rates.
  EXPECT_NEAR(normal_quantile(yn.probability(0.2)) - normal_quantile(s.false_alarm_rate()), 2.0, 1e-9);
}

TEST(SignalDetection, LapsesAnswerAtRandom) {
  SignalDetection s;
  s.alpha = 0.01;  // d' huge: without lapses always correct
  s.lapse = 0.1;
  const Observer o(s);
  EXPECT_NEAR(o.probability(1.0), 0.95, 1e-9);
  auto [p, se] = rate(o, 1.0, 100000, 4);
  EXPECT_NEAR(p, 0.95, 4 * se);
}

TEST(SignalDetection, RatingsFollowTheEvidence) {
  SignalDetection s;
  s.task = Task::YesNo;
  s.alpha = 0.1;
  s.criterion = 0.5;
  for (int k = 0; k < 9; ++k) s.rating_criteria.push_back(-2.0 + 0.5 * k);
  const Observer o(s);
  std::mt19937_64 rng(9);
  double signal = 0, noise = 0;
  for (int i = 0; i < 20000; ++i) {
    const Response r = o.respond(0.2, rng);
    ASSERT_GE(r.rating, 0);
    ASSERT_LE(r.rating, 9);
    signal += r.rating;
    noise += o.respond(0.0, rng).rating;
  }
  // Errors are rated nearer 0 (confident an error is present) than unchanged motions.
  EXPECT_LT(signal / 20000, noise / 20000 - 2.0);
}

TEST(PaperObserver, PlantsTable2AtDprimeQuarter) {
  BALLISTIC_REQUIRE_SHARED();
  // The built-in lines equal the reference table ...
  for (const auto& row : read_tsv(shared_dir() / "reference" / "table1_sensitivity.tsv")) {
    const RegressionLine l = table1_line(parse_condition(row.at("condition")));
    EXPECT_DOUBLE_EQ(l.intercept, std::stod(row.at("intercept")));
    EXPECT_DOUBLE_EQ(l.slope, std::stod(row.at("slope")));
  }
  // ... and their observers reach d' = 0.25 at Table 2's limits (|E| in m/s; gravity as the
  // change from -9.8 m/s^2), within the table's stated tolerance.
  const auto at_quarter = [](PaperCondition c) {
    const SignalDetection s = paper_observer(c);
    double lo = 0, hi = 10;
    for (int i = 0; i < 200; ++i) { const double m = 0.5 * (lo + hi); (s.dprime(m) < 0.25 ? lo : hi) = m; }
    return 0.5 * (lo + hi);
  };
  for (const auto& row : read_tsv(shared_dir() / "reference" / "table2_thresholds.tsv")) {
    const std::string v = row.at("variety");
    const double lower = std::stod(row.at("lower")), upper = std::stod(row.at("upper"));
    if (v == "horizontal") {
      EXPECT_NEAR(at_quarter(PaperCondition::HorizontalAcceleration), upper, 0.015);
      EXPECT_NEAR(-at_quarter(PaperCondition::HorizontalDeceleration), lower, 0.015);
    } else if (v == "vertical") {
      EXPECT_NEAR(at_quarter(PaperCondition::VerticalAcceleration), upper, 0.015);
      EXPECT_NEAR(-at_quarter(PaperCondition::VerticalDeceleration), lower, 0.015);
    } else {
      EXPECT_NEAR(-9.8 + at_quarter(PaperCondition::GravityDecreased), upper, 0.15);
      EXPECT_NEAR(-9.8 - at_quarter(PaperCondition::GravityIncreased), lower, 0.15);
    }
  }
}

// A signal-detection observer's d' is of |E|, so the level of a probability is a magnitude
// even when the range searched reaches below 0 (staircase-sim's bracket round its start): for
// the 2AFC paper observer on H_accel (d' = 2.44 |E|), P(correct) = 0.7071 at d' = sqrt(2)
// z(0.7071).
TEST(PaperObserver, TheLevelOfAProbabilityIsAMagnitude) {
  const Observer o(paper_observer(PaperCondition::HorizontalAcceleration, Task::TwoInterval));
  const double p = 1 / std::numbers::sqrt2, expected = std::numbers::sqrt2 * normal_quantile(p) / 2.44;
  EXPECT_NEAR(o.level_for(p, -1500.0, 1500.0), expected, 1e-9);
  EXPECT_NEAR(o.level_for(p, 0.0, 2.0), expected, 1e-9);
  EXPECT_THROW(o.level_for(p, -2.0, -1.0), std::domain_error);  // nothing of [0, -1] reaches it
}

TEST(PaperObserver, SpreadScalesSensitivityBetweenParticipants) {
  const SignalDetection mean = paper_observer(PaperCondition::HorizontalAcceleration, Task::YesNo, 0.3, 0.0);
  const SignalDetection keen = paper_observer(PaperCondition::HorizontalAcceleration, Task::YesNo, 0.3, 1.0);
  EXPECT_NEAR(keen.dprime(0.5) / mean.dprime(0.5), std::exp(0.3), 1e-12);
}

TEST(ObserverSpec, ParsesAndRefusesByName) {
  EXPECT_NEAR(parse_observer("cumnorm:alpha=0.5,beta=0.2,gamma=0.5,lambda=0.02").probability(0.5), 0.74, 1e-12);
  EXPECT_NEAR(parse_observer("sdt2afc:alpha=0.1,beta=1").probability(0.1), normal_cdf(1 / std::numbers::sqrt2), 1e-12);
  EXPECT_NEAR(parse_observer("paper:condition=H_accel,c=0").probability(0.5), normal_cdf(1.22), 1e-12);
  const auto message = [](const char* spec) {
    try { parse_observer(spec); } catch (const std::invalid_argument& e) { return std::string(e.what()); }
    return std::string("no error");
  };
  EXPECT_NE(message("cumnorm:alpha=0.5").find("beta"), std::string::npos);
  EXPECT_NE(message("cumnorm:alpha=0.5,beta=-1").find("beta"), std::string::npos);
  EXPECT_NE(message("cumnorm:alpha=x,beta=1").find("alpha=x"), std::string::npos);
  EXPECT_NE(message("cumnorm:alpha=0.5,beta=1,gamma=0.7,lambda=0.4").find("gamma"), std::string::npos);
  EXPECT_NE(message("cumnorm:alpha=0.5,beta=1,colour=red").find("colour"), std::string::npos);
  EXPECT_NE(message("gaussian:alpha=1").find("kind"), std::string::npos);
  EXPECT_NE(message("paper:condition=Z").find("'Z'"), std::string::npos);
  EXPECT_NE(message("sdt2afc:beta=1").find("alpha"), std::string::npos);
}
