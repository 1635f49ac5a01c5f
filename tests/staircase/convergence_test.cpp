// Done-when 1: staircases converge on their stated targets against known observers.
#include <cmath>

#include <gtest/gtest.h>

#include "ballistic/staircase/simulation.h"

using namespace ballistic::staircase;
using namespace ballistic::core;

namespace {

// A two-interval observer: psi = 0.5 + 0.5 Phi((x - 0.5) / 0.2). Its spread (F from 0.25 to
// 0.75) is 1.349 * 0.2 = 0.27 m/s, so a final step of 0.04 is well under a quarter of it.
const PsychometricFunction kObserver{Family::CumulativeNormal, 0.5, 0.2, 0.5, 0.0};
constexpr double kSpread = 1.349 * 0.2;

struct Case {
  const char* name;
  Rule rule;
  double down_ratio;  // down step = ratio * up step
};

class Convergence : public ::testing::TestWithParam<Case> {};

TEST_P(Convergence, ProportionAndEstimateHitTheTarget) {
  const Case& k = GetParam();
  StaircaseConfig c;
  c.rule = k.rule;
  c.start = 0.9;
  c.up_steps = {0.16, 0.08, 0.04};
  for (double u : c.up_steps) c.down_steps.push_back(u * k.down_ratio);
  c.max_reversals = 30;
  c.discard_reversals = 8;
  const double final_step = c.up_steps.back();
  ASSERT_LE(final_step, kSpread / 4);
  SimulationOptions o;
  o.runs = 2000;
  o.seed = 7;
  const SimulationSummary s = simulate(c, Observer(kObserver), o);
  EXPECT_EQ(s.unfinished_runs, 0);
  EXPECT_NEAR(s.positive_rate, s.target_p, 0.03) << k.name;
  EXPECT_NEAR(s.mean_estimate, s.true_level, final_step) << k.name;
  // The true level is where the observer's probability is the target.
  EXPECT_NEAR(kObserver(s.true_level), s.target_p, 1e-9);
}

INSTANTIATE_TEST_SUITE_P(Rules, Convergence,
                         ::testing::Values(Case{"1up2down", {2, 1}, 1.0}, Case{"1up3down", {3, 1}, 1.0},
                                           Case{"weighted1up1down", {1, 1}, 1.0 / 3.0},
                                           Case{"garciaperez2down", {2, 1}, 0.5488}),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(Convergence, EqualLargeStepsOneUpTwoDownUndershoots) {
  // Steps of 0.16 m/s, 0.6 of the spread: the estimate falls below the 70.7 % point, by about
  // 0.04 m/s (15 % of the spread) for this observer; small steps remove the bias (above).
  StaircaseConfig c;
  c.rule = {2, 1};
  c.start = 0.9;
  c.steps = {0.16};
  c.max_reversals = 30;
  c.discard_reversals = 8;
  SimulationOptions o;
  o.runs = 4000;
  o.seed = 11;
  const SimulationSummary s = simulate(c, Observer(kObserver), o);
  const double bias = s.mean_estimate - s.true_level;
  EXPECT_LT(bias, -0.02);
  EXPECT_GT(bias, -0.06);
  std::printf("equal 0.16 m/s steps, 1-up-2-down: bias %.4f m/s (%.0f %% of the spread)\n", bias, 100 * bias / kSpread);
}

TEST(Simulation, SameSeedSameSummary) {
  StaircaseConfig c;
  c.rule = {3, 1};
  c.start = 0.8;
  c.steps = {0.1, 0.05};
  SimulationOptions o;
  o.runs = 50;
  const SimulationSummary a = simulate(c, Observer(kObserver), o), b = simulate(c, Observer(kObserver), o);
  EXPECT_EQ(a.mean_estimate, b.mean_estimate);
  EXPECT_EQ(a.total_trials, b.total_trials);
  o.seed = 2;
  EXPECT_NE(simulate(c, Observer(kObserver), o).total_trials, a.total_trials);
}

}  // namespace
