#include <cmath>

#include <gtest/gtest.h>

#include "ballistic/staircase/staircase.h"
#include "support.h"

using namespace ballistic::staircase;
using namespace ballistic::testing;

namespace {
StaircaseConfig linear(Rule rule, double start, std::vector<double> steps) {
  StaircaseConfig c;
  c.rule = rule;
  c.start = start;
  c.steps = std::move(steps);
  return c;
}
}  // namespace

TEST(Rule, BothSpellingsNameTheSameRule) {
  EXPECT_EQ(parse_rule("3-down-1-up"), (Rule{3, 1}));
  EXPECT_EQ(parse_rule("1-up-3-down"), (Rule{3, 1}));
  EXPECT_EQ(parse_rule("2-up-1-down"), (Rule{1, 2}));
  EXPECT_EQ(rule_name({3, 1}), "1-up-3-down");
  for (const char* bad : {"3-down", "0-up-2-down", "1-up-1-up", "a-up-2-down", "1-left-2-down", "-1-up-2-down"})
    EXPECT_THROW(parse_rule(bad), std::invalid_argument) << bad;
}

TEST(Target, LevittTableFromTheReference) {
  BALLISTIC_REQUIRE_SHARED();
  for (const auto& row : read_tsv(shared_dir() / "reference" / "levitt_targets.tsv")) {
    const Rule r{std::stoi(row.at("n_down")), std::stoi(row.at("n_up"))};
    EXPECT_NEAR(target_probability(r, 1.0, 1.0), std::stod(row.at("target_p")), 1e-6) << row.at("rule");
  }
}

TEST(Target, WeightedAndGarciaPerezSteps) {
  // Kaernbach: 1-up/1-down with up u and down d converges on u / (u + d).
  EXPECT_NEAR(target_probability({1, 1}, 1.0, 3.0), 0.75, 1e-9);
  // n-down/1-up: p^n = u / (u + d).
  for (int n = 1; n <= 4; ++n) {
    const double r = garcia_perez_ratio(n);
    EXPECT_NEAR(std::pow(target_probability({n, 1}, r, 1.0), n), 1.0 / (1.0 + r), 1e-9) << n;
  }
  // Garcia-Perez (1998): these ratios put 1- to 4-down near 77.8, 80.4, 83.1 and 85.8 %.
  EXPECT_NEAR(target_probability({1, 1}, garcia_perez_ratio(1), 1.0), 0.7785, 5e-4);
  EXPECT_NEAR(target_probability({4, 1}, garcia_perez_ratio(4), 1.0), 0.8584, 5e-4);
  EXPECT_THROW(garcia_perez_ratio(5), std::invalid_argument);
}

TEST(Staircase, TwoDownOneUpByHand) {
  Staircase s(linear({2, 1}, 1.0, {0.1}));
  // Levitt's counting: two positives in a row step down, one negative steps up, a step resets.
  const bool responses[] = {true, true, true, false, true, true};
  const double presented[] = {1.0, 1.0, 0.9, 0.9, 1.0, 1.0};
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(s.level(), presented[i], 1e-12) << "trial " << i;
    s.update(responses[i]);
  }
  EXPECT_NEAR(s.level(), 0.9, 1e-12);
  ASSERT_EQ(s.reversals(), 2);
  EXPECT_NEAR(s.reversal_levels()[0], 0.9, 1e-12);  // turned up at 0.9
  EXPECT_NEAR(s.reversal_levels()[1], 1.0, 1e-12);  // turned down at 1.0
}

TEST(Staircase, InitialOneUpOneDownUntilTheFirstReversal) {
  StaircaseConfig c = linear({3, 1}, 1.0, {0.1});
  c.initial_one_up_one_down = true;
  Staircase s(c);
  s.update(true);   // 1-down while in the initial phase: 0.9
  EXPECT_NEAR(s.level(), 0.9, 1e-12);
  s.update(true);   // 0.8
  s.update(false);  // up, first reversal: 0.9; from now on 3-down
  EXPECT_NEAR(s.level(), 0.9, 1e-12);
  s.update(true);
  s.update(true);
  EXPECT_NEAR(s.level(), 0.9, 1e-12);
  s.update(true);
  EXPECT_NEAR(s.level(), 0.8, 1e-12);
}

TEST(Staircase, StepsByReversalCountAndSeparateUpDown) {
  StaircaseConfig c = linear({1, 1}, 1.0, {0.4, 0.2, 0.1});
  Staircase s(c);
  s.update(true);   // down 0.4 -> 0.6
  s.update(false);  // reversal 1, step list index 1: up 0.2 -> 0.8
  s.update(true);   // reversal 2, index 2: down 0.1 -> 0.7
  s.update(true);   // no reversal, last step repeats: 0.6
  EXPECT_NEAR(s.level(), 0.6, 1e-12);
  c.steps = {1.0};
  c.down_steps = {0.25};
  c.up_steps = {0.75};
  Staircase w(c);
  w.update(true);
  EXPECT_NEAR(w.level(), 0.75, 1e-12);
  w.update(false);
  EXPECT_NEAR(w.level(), 1.5, 1e-12);
  EXPECT_NEAR(w.target_probability(), 0.75, 1e-9);
}

TEST(Staircase, BoundsClampAndAreCounted) {
  StaircaseConfig c = linear({1, 1}, 0.1, {0.3});
  c.min_level = -0.4;
  c.max_level = 0.5;
  Staircase s(c);
  s.update(true);   // 0.1 - 0.3 = -0.2: a linear staircase may cross zero
  EXPECT_NEAR(s.level(), -0.2, 1e-12);
  s.update(true);   // -0.5 clamps to -0.4
  EXPECT_NEAR(s.level(), -0.4, 1e-12);
  s.update(true);   // presented at the bound
  s.update(true);
  EXPECT_EQ(s.trials_at_bound(), 2);
}

TEST(Staircase, LogAndDecibelSteps) {
  StaircaseConfig c = linear({1, 1}, 1.0, {0.5});
  c.step_type = StepType::Log10;
  Staircase s(c);
  s.update(true);
  EXPECT_NEAR(s.level(), std::pow(10.0, -0.5), 1e-12);
  c.step_type = StepType::Decibel;
  c.steps = {6.0};
  Staircase d(c);
  d.update(false);
  EXPECT_NEAR(d.level(), std::pow(10.0, 6.0 / 20.0), 1e-12);  // about twice
  // The estimate of a log staircase is the geometric mean of its reversal levels.
  c.step_type = StepType::Log10;
  c.steps = {1.0};
  c.discard_reversals = 0;
  Staircase g(c);
  for (bool r : {true, false, true, false, true}) g.update(r);  // reversals at 0.1, 1, 0.1, 1
  const Estimate e = g.estimate();
  EXPECT_EQ(e.count, 4);
  EXPECT_NEAR(e.mean, std::sqrt(0.1 * 1.0), 1e-12);
  c.start = -1.0;
  EXPECT_THROW(Staircase{c}, std::invalid_argument);
}

TEST(Staircase, TerminationModes) {
  const auto run = [](Termination t, int reversals, int trials) {
    StaircaseConfig c = linear({1, 1}, 1.0, {0.1});
    c.termination = t;
    c.max_reversals = reversals;
    c.max_trials = trials;
    Staircase s(c);
    // Alternating responses reverse on every trial after the first.
    bool r = true;
    while (!s.finished() && s.trials() < 1000) { s.update(r); r = !r; }
    return std::make_pair(s.trials(), s.reversals());
  };
  EXPECT_EQ(run(Termination::Reversals, 5, 0).second, 5);
  EXPECT_EQ(run(Termination::Trials, 0, 7).first, 7);
  EXPECT_EQ(run(Termination::Either, 5, 100).second, 5);
  EXPECT_EQ(run(Termination::Either, 100, 7).first, 7);
  EXPECT_EQ(run(Termination::Both, 5, 20).first, 20);
  EXPECT_EQ(run(Termination::Both, 30, 20).second, 30);
}

TEST(Staircase, EstimateDiscardsAndKeepsTheLastK) {
  StaircaseConfig c = linear({1, 1}, 1.0, {0.1});
  c.discard_reversals = 2;
  c.estimate_reversals = 0;
  Staircase s(c);
  EXPECT_FALSE(s.estimate().valid());
  // Down three times, then alternate: reversals at 0.7, 0.8, 0.7, 0.8, ...
  for (bool r : {true, true, true, false, true, false, true, false}) s.update(r);
  ASSERT_EQ(s.reversals(), 5);
  Estimate e = s.estimate();  // reversals 3-5: 0.7, 0.8, 0.7
  EXPECT_EQ(e.count, 3);
  EXPECT_NEAR(e.mean, (0.7 + 0.8 + 0.7) / 3, 1e-12);
  EXPECT_NEAR(e.sd, std::sqrt(((0.7 - e.mean) * (0.7 - e.mean) * 2 + (0.8 - e.mean) * (0.8 - e.mean)) / 2), 1e-12);
  c.estimate_reversals = 2;
  const Staircase last2 = Staircase::replay(c, s.history());
  EXPECT_NEAR(last2.estimate().mean, 0.75, 1e-12);
}

TEST(Staircase, InvalidConfigurationsNameTheField) {
  const auto message = [](StaircaseConfig c) {
    try { Staircase s(c); } catch (const std::invalid_argument& e) { return std::string(e.what()); }
    return std::string("no error");
  };
  StaircaseConfig ok = linear({2, 1}, 1.0, {0.1});
  StaircaseConfig c = ok; c.rule.down = 0;
  EXPECT_NE(message(c).find("rule"), std::string::npos);
  c = ok; c.rule.up = -1;
  EXPECT_NE(message(c).find("rule"), std::string::npos);
  c = ok; c.steps = {0.1, 0.0};
  EXPECT_NE(message(c).find("steps"), std::string::npos);
  c = ok; c.up_steps = {-0.2};
  EXPECT_NE(message(c).find("up_steps"), std::string::npos);
  c = ok; c.start = NAN;
  EXPECT_NE(message(c).find("start"), std::string::npos);
  c = ok; c.min_level = 2.0; c.max_level = 3.0;
  EXPECT_NE(message(c).find("start"), std::string::npos);
  c = ok; c.min_level = NAN;
  EXPECT_NE(message(c).find("min"), std::string::npos);
  c = ok; c.max_reversals = 0;
  EXPECT_NE(message(c).find("max_reversals"), std::string::npos);
  c = ok; c.termination = Termination::Trials;
  EXPECT_NE(message(c).find("max_trials"), std::string::npos);
  c = ok; c.discard_reversals = -1;
  EXPECT_NE(message(c).find("discard_reversals"), std::string::npos);
  EXPECT_EQ(message(ok), "no error");
}
