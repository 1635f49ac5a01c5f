// The report's statistics as analysis summaries: an answer, or a status and the reason, never
// an exception for data that say nothing.
#include <cmath>
#include <map>
#include <string>

#include <gtest/gtest.h>

#include "ballistic/analysis/summaries.h"

using namespace ballistic::analysis;
using ballistic::core::Family;
using ballistic::core::Task;

// Closed form: 1, 2, 3 have mean 2, SD 1, s.e. 1/sqrt 3, and t(0.975, 2) = 4.302653.
TEST(Summaries, MeanWithTIntervalOfTheFiniteValues) {
  const MeanSummary m = mean_with_t_interval({1.0, NAN, 2.0, INFINITY, 3.0});
  EXPECT_EQ(m.n, 3);
  EXPECT_EQ(m.left_out, 2);
  EXPECT_DOUBLE_EQ(m.mean, 2.0);
  EXPECT_NEAR(m.sem, 1 / std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(m.ci[1] - m.mean, 4.302653 / std::sqrt(3.0), 1e-5);
  const MeanSummary one = mean_with_t_interval({5.0});
  EXPECT_EQ(one.n, 1);
  EXPECT_TRUE(std::isnan(one.mean));
}

// Data with one level cannot be fitted: the summary says so, in the fit's words.
TEST(Summaries, AThresholdThatCannotBeFittedSaysWhy) {
  const Data one_level = Data::grouped({0.2}, {15}, {20});
  FitOptions o;
  o.task = Task::TwoInterval;
  BootstrapOptions b;
  b.samples = 20;
  b.target = Target::probability(0.75);
  const ThresholdSummary pooled = pooled_threshold(one_level, o, {Family::CumulativeNormal, Family::Weibull}, b);
  EXPECT_FALSE(pooled.ok);
  EXPECT_NE(pooled.message.find("two distinct"), std::string::npos) << pooled.message;
  const ThresholdSummary own = fitted_threshold(one_level, o, b);
  EXPECT_FALSE(own.ok);
  EXPECT_NE(own.message.find("two distinct"), std::string::npos) << own.message;
  const GroupSummary g = group_summary({one_level}, o, {Family::CumulativeNormal}, b.target);
  EXPECT_FALSE(g.ok);
  EXPECT_FALSE(g.message.empty());
  // Data that can be fitted give a threshold where the fitted function reaches the target.
  const Data d = Data::grouped({0.05, 0.1, 0.2, 0.4}, {11, 14, 18, 20}, {20, 20, 20, 20});
  const ThresholdSummary fitted = pooled_threshold(d, o, {Family::CumulativeNormal}, b);
  ASSERT_TRUE(fitted.ok) << fitted.message;
  EXPECT_NEAR(fitted.fit.probability(fitted.threshold), 0.75, 1e-9);
  EXPECT_LE(fitted.ci[0], fitted.threshold);
  EXPECT_GE(fitted.ci[1], fitted.threshold);
}

// The paired test uses the participants with a usable threshold in both conditions and counts
// the others; the ratio is b's over a's.
TEST(Summaries, ComparisonsCountTheParticipantsTheyLeaveOut) {
  const Data d = Data::grouped({0.05, 0.1, 0.2, 0.4}, {11, 14, 18, 20}, {20, 20, 20, 20});
  ThresholdSummary a, b;
  a.threshold = 0.2;
  b.threshold = 0.3;
  const std::map<std::string, double> pa{{"p1", 0.2}, {"p2", 0.1}, {"p3", NAN}, {"p4", 0.3}};
  const std::map<std::string, double> pb{{"p1", 0.3}, {"p2", 0.2}, {"p3", 0.2}, {"p4", -1.0}, {"p5", 0.4}};
  FitOptions o;
  o.task = Task::TwoInterval;
  ComparisonOptions co;
  co.samples = 20;
  const ThresholdComparison c = compare_thresholds(d, d, a, b, pa, pb, o, co, 1);
  EXPECT_NEAR(c.ratio, 1.5, 1e-12);
  EXPECT_EQ(c.participants, 2);
  EXPECT_EQ(c.left_out, 3);  // p3 (NaN in a), p4 (negative in b), p5 (not in a)
  EXPECT_TRUE(c.tested) << c.message;
  EXPECT_TRUE(std::isnan(c.ratio_ci[0]));  // no bootstrap samples
}
