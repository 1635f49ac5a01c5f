// QUEST+ against an independent computation: the posterior as a direct product over the grid,
// and the expected entropy of each stimulus from the posteriors each response would leave.
#include "ballistic/staircase/quest_plus.h"

#include <cmath>
#include <random>
#include <set>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "ballistic/staircase/controller.h"

namespace {

using namespace ballistic::staircase;

QuestPlusConfig small_grid() {
  QuestPlusConfig c;
  c.family = ballistic::core::Family::Weibull;
  c.scale = WeibullScale::Linear;
  c.stimuli = linear_grid(0.05, 2.0, 40);
  c.threshold.values = linear_grid(0.1, 1.5, 20);
  c.slope.values = linear_grid(1.0, 6.0, 20);
  c.guess.values = {0.5};
  c.lapse.values = {0.0, 0.02, 0.04};
  c.max_trials = 40;
  return c;
}

// The test's own model: Watson's Weibull, written out, in the axes' order.
struct Cell {
  double t, beta, gamma, delta;
};
std::vector<Cell> cells_of(const QuestPlusConfig& c) {
  std::vector<Cell> out;
  for (double t : c.threshold.values)
    for (double b : c.slope.values)
      for (double g : c.guess.values)
        for (double d : c.lapse.values) out.push_back({t, b, g, d});
  return out;
}
double likelihood(const Cell& k, double x, bool positive) {
  const double survive = std::exp(-std::pow(x / k.t, k.beta));
  return positive ? 1.0 - k.delta - (1.0 - k.gamma - k.delta) * survive : k.delta + (1.0 - k.gamma - k.delta) * survive;
}

// prior (uniform) times the likelihood of every response so far, normalised at the end.
std::vector<double> direct_posterior(const std::vector<Cell>& cells, const std::vector<std::pair<double, bool>>& trials) {
  std::vector<double> p(cells.size());
  double sum = 0;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    double v = 1.0;
    for (const auto& [x, r] : trials) v *= likelihood(cells[i], x, r);
    p[i] = v;
    sum += v;
  }
  for (double& v : p) v /= sum;
  return p;
}

double entropy_of(const std::vector<double>& p) {
  double h = 0;
  for (double v : p)
    if (v > 0) h -= v * std::log(v);
  return h;
}

// E[H] for each stimulus: sum over responses of P(r) times the entropy of the posterior r leaves.
std::vector<double> direct_expected_entropies(const std::vector<Cell>& cells, const std::vector<double>& post,
                                              const std::vector<double>& stimuli) {
  std::vector<double> out;
  for (double x : stimuli) {
    double eh = 0;
    for (bool r : {true, false}) {
      std::vector<double> q(cells.size());
      double pr = 0;
      for (std::size_t i = 0; i < cells.size(); ++i) { q[i] = post[i] * likelihood(cells[i], x, r); pr += q[i]; }
      for (double& v : q) v /= pr;
      eh += pr * entropy_of(q);
    }
    out.push_back(eh);
  }
  return out;
}

// Equal to 1e-12 relative. Weights far below the normal range of doubles (about 2.2e-308) have
// too few mantissa bits for that; there both must merely be ~0.
void expect_same_posterior(const std::vector<double>& mine, const std::vector<double>& direct, int trial) {
  ASSERT_EQ(mine.size(), direct.size());
  for (std::size_t i = 0; i < direct.size(); ++i) {
    if (direct[i] > 1e-290) ASSERT_NEAR(mine[i], direct[i], 1e-12 * direct[i]) << "trial " << trial << ", cell " << i;
    else ASSERT_LT(mine[i], 1e-280) << "trial " << trial << ", cell " << i;
  }
}

int argmin(const std::vector<double>& v) {
  int best = 0;
  for (int i = 1; i < static_cast<int>(v.size()); ++i)
    if (v[i] < v[best]) best = i;
  return best;
}

TEST(QuestPlus, PosteriorAndChoicesMatchADirectComputationOverTheGrid) {
  const QuestPlusConfig config = small_grid();
  const std::vector<Cell> cells = cells_of(config);
  QuestPlus q(config);
  ASSERT_EQ(q.posterior().size(), cells.size());
  // A scripted observer: correct where its own Weibull (t 0.6, beta 3) says so, from a fixed stream.
  std::mt19937_64 rng(11);
  std::vector<std::pair<double, bool>> trials;
  std::set<int> chosen;
  for (int t = 0; t < config.max_trials; ++t) {
    const std::vector<double> post = direct_posterior(cells, trials);
    expect_same_posterior(q.posterior(), post, t);
    const std::vector<double> eh = direct_expected_entropies(cells, post, config.stimuli);
    ASSERT_EQ(q.level_index(), argmin(eh)) << "trial " << t;
    const std::vector<double> mine = q.expected_entropies();
    for (std::size_t s = 0; s < eh.size(); ++s) ASSERT_NEAR(mine[s], eh[s], 1e-10) << "trial " << t << ", stimulus " << s;
    ASSERT_NEAR(q.entropy(), entropy_of(post), 1e-10);
    const double x = q.level();
    chosen.insert(q.level_index());
    const bool correct = std::uniform_real_distribution<double>(0, 1)(rng) < likelihood({0.6, 3.0, 0.5, 0.02}, x, true);
    q.update(correct);
    trials.push_back({x, correct});
  }
  EXPECT_TRUE(q.finished());
  EXPECT_GT(chosen.size(), 3u);  // it explores, not one level over and over
  const std::vector<double> post = direct_posterior(cells, trials);
  expect_same_posterior(q.posterior(), post, config.max_trials);
  int normal = 0;
  for (double p : post) normal += p > 1e-290;
  EXPECT_GT(normal, 300);  // most cells are compared to 1e-12
  // The estimate's means are the direct posterior's.
  double mt = 0, mb = 0;
  for (std::size_t i = 0; i < cells.size(); ++i) { mt += post[i] * cells[i].t; mb += post[i] * cells[i].beta; }
  const QuestEstimate e = q.estimate();
  EXPECT_NEAR(e.parameters[0].mean, mt, 1e-12);
  EXPECT_NEAR(e.parameters[1].mean, mb, 1e-12);
  EXPECT_NEAR(e.parameters[2].mean, 0.5, 1e-15);
  EXPECT_GT(e.parameters[0].sd, 0.0);
}

// The test's own target level of a cell (where its Weibull reaches 0.794), and the expected
// posterior variance of it after each stimulus: sum over responses of P(r) Var(T | r).
double target_of(const Cell& k, double p) {
  const double f = (p - k.gamma) / (1.0 - k.gamma - k.delta);
  return k.t * std::pow(-std::log(1.0 - f), 1.0 / k.beta);
}
std::vector<double> direct_expected_variances(const std::vector<Cell>& cells, const std::vector<double>& post,
                                              const std::vector<double>& stimuli, double p) {
  std::vector<double> out;
  for (double x : stimuli) {
    double ev = 0;
    for (bool r : {true, false}) {
      double pr = 0, m = 0, m2 = 0;
      for (std::size_t i = 0; i < cells.size(); ++i) {
        const double w = post[i] * likelihood(cells[i], x, r), t = target_of(cells[i], p);
        pr += w;
        m += w * t;
        m2 += w * t * t;
      }
      ev += pr * (m2 / pr - (m / pr) * (m / pr));
    }
    out.push_back(ev);
  }
  return out;
}

TEST(QuestPlus, MinVarianceChoosesTheLeastExpectedVarianceOfTheTargetLevel) {
  QuestPlusConfig config = small_grid();
  config.selection = QuestSelection::MinVariance;
  config.max_trials = 25;
  const std::vector<Cell> cells = cells_of(config);
  QuestPlus q(config);
  std::mt19937_64 rng(12);
  std::vector<std::pair<double, bool>> trials;
  for (int t = 0; t < config.max_trials; ++t) {
    const std::vector<double> post = direct_posterior(cells, trials);
    const std::vector<double> ev = direct_expected_variances(cells, post, config.stimuli, config.target_probability);
    const std::vector<double> mine = q.expected_level_variances();
    for (std::size_t s = 0; s < ev.size(); ++s) ASSERT_NEAR(mine[s], ev[s], 1e-12) << "trial " << t << ", stimulus " << s;
    ASSERT_EQ(q.level_index(), argmin(ev)) << "trial " << t;
    double m = 0;
    for (std::size_t i = 0; i < cells.size(); ++i) m += post[i] * target_of(cells[i], config.target_probability);
    ASSERT_NEAR(q.estimate().level.mean, m, 1e-12);
    const double x = q.level();
    const bool correct = std::uniform_real_distribution<double>(0, 1)(rng) < likelihood({0.6, 3.0, 0.5, 0.02}, x, true);
    q.update(correct);
    trials.push_back({x, correct});
  }
}

TEST(QuestPlus, APriorWeightsTheStartingPosterior) {
  QuestPlusConfig c = small_grid();
  c.lapse.values = {0.02};
  c.threshold.prior.assign(c.threshold.values.size(), 1.0);
  c.threshold.prior[3] = 4.0;
  const QuestPlus q(c);
  const std::size_t per_threshold = c.slope.values.size();
  EXPECT_NEAR(q.posterior()[3 * per_threshold] / q.posterior()[0], 4.0, 1e-12);
  double total = 0;
  for (double p : q.posterior()) total += p;
  EXPECT_NEAR(total, 1.0, 1e-12);
}

TEST(QuestPlus, StateRoundTripsAndReplaysToTheSameLevels) {
  QuestPlusConfig c = small_grid();
  c.selection = QuestSelection::MinNEntropy;
  c.best_n = 4;
  c.seed = 5;
  QuestPlus a(c);
  std::mt19937_64 rng(2);
  for (int t = 0; t < 12; ++t) a.update(std::uniform_real_distribution<double>(0, 1)(rng) < 0.75);
  a.observe(0.0, false);  // an observation off its own choices
  QuestPlus b = QuestPlus::from_json(a.to_json());
  EXPECT_TRUE(a == b);
  EXPECT_EQ(b.trials(), 12);
  for (int t = 0; t < 10; ++t) {
    const bool r = t % 3 != 0;
    a.update(r);
    b.update(r);
    ASSERT_EQ(a.level(), b.level()) << t;
  }
  EXPECT_TRUE(a == QuestPlus::replay(c, a.history()));
  auto tampered = a.history();
  tampered[4].level = c.stimuli[(a.history()[4].level == c.stimuli[0]) ? 1 : 0];
  EXPECT_THROW(QuestPlus::replay(c, tampered), std::invalid_argument);
  EXPECT_THROW(QuestPlus::from_json("{\"config\": 1}"), std::invalid_argument);
  EXPECT_THROW(QuestPlus::from_json("not json"), std::invalid_argument);
  // Through the controller too.
  const Controller ctl(a);
  EXPECT_TRUE(Controller::from_json(ctl.to_json()) == ctl);
}

TEST(QuestPlus, MinNEntropyDrawsAmongTheBestAndBoundsRepeats) {
  QuestPlusConfig c = small_grid();
  c.selection = QuestSelection::MinNEntropy;
  c.best_n = 3;
  c.max_repeats = 2;
  c.max_trials = 60;
  for (std::uint64_t seed : {1u, 2u}) {
    c.seed = seed;
    QuestPlus q(c);
    int run = 0, last = -1;
    std::mt19937_64 rng(9);
    while (!q.finished()) {
      // The pick is one of the 3 least expected entropies (or, barred, the next allowed).
      const std::vector<double> eh = q.expected_entropies();
      int better = 0;
      for (double v : eh) better += v < eh[q.level_index()];
      EXPECT_LT(better, 4);
      run = q.level_index() == last ? run + 1 : 1;
      last = q.level_index();
      EXPECT_LE(run, 2);
      q.update(std::uniform_real_distribution<double>(0, 1)(rng) < 0.8);
    }
  }
  c.seed = 1;
  QuestPlus a(c), b(c);
  c.seed = 2;
  QuestPlus other(c);
  std::vector<double> la, lb, lo;
  for (int t = 0; t < 30; ++t) {
    la.push_back(a.level()); lb.push_back(b.level()); lo.push_back(other.level());
    a.update(t % 4 != 0); b.update(t % 4 != 0); other.update(t % 4 != 0);
  }
  EXPECT_EQ(la, lb);
  EXPECT_NE(la, lo);
}

TEST(QuestPlus, AnImpossibleResponseIsRefusedAndChangesNothing) {
  QuestPlusConfig c = small_grid();
  c.guess.values = {0.0};  // yes/no without false alarms: "yes" to nothing has probability 0
  QuestPlus q(c);
  const QuestPlus before = q;
  EXPECT_THROW(q.observe(0.0, true), std::domain_error);
  EXPECT_TRUE(q == before);
  EXPECT_THROW(q.observe(-1.0, true), std::invalid_argument);
}

TEST(QuestPlus, BadConfigsAreRefusedNamingTheField) {
  const auto refused = [](auto change, const char* field) {
    QuestPlusConfig c = small_grid();
    change(c);
    try {
      c.validate();
      ADD_FAILURE() << "accepted; expected a complaint about " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  refused([](QuestPlusConfig& c) { c.stimuli = {}; }, "stimuli");
  refused([](QuestPlusConfig& c) { c.stimuli = {0.2, 0.1}; }, "stimuli");
  refused([](QuestPlusConfig& c) { c.slope.values = {0.0, 1.0}; }, "slope");
  refused([](QuestPlusConfig& c) { c.threshold.prior = {1.0}; }, "threshold prior");
  refused([](QuestPlusConfig& c) { c.lapse.values = {0.0}; }, "lapse");
  refused([](QuestPlusConfig& c) { c.target_probability = 0.4; }, "target_probability");
  refused([](QuestPlusConfig& c) { c.max_trials = 0; }, "never finishes");
  refused([](QuestPlusConfig& c) { c.threads = 3; }, "threads");
}

// The paper's yes/no line: d' = a + b|x|, criterion c. The target level is where d' = 0.25.
TEST(QuestPlus, TheSdtLineModelIsThePapersYesNoModel) {
  QuestPlusConfig c;
  c.family = ballistic::core::Family::SignalDetectionLinear;
  c.stimuli = linear_grid(0.0, 1.0, 11);
  c.threshold.values = {-0.5, 0.0};  // intercepts
  c.slope.values = {2.0, 4.0};
  c.guess.values = {0.5, 1.0};       // criteria
  c.lapse.values = {0.04};
  c.max_trials = 10;
  const QuestPlus q(c);
  // P("error") at 0.3 for a = -0.5, b = 4, c = 1: lapse / 2 + (1 - lapse) Phi(0.7 - 1).
  const double phi = 0.5 * std::erfc(0.3 / std::sqrt(2.0));
  EXPECT_NEAR(q.probability(0.3, {-0.5, 4.0, 1.0, 0.04}), 0.02 + 0.96 * phi, 1e-15);
  // A catch trial: d' = 0 whatever the line.
  EXPECT_NEAR(q.probability(0.0, {-0.5, 4.0, 1.0, 0.04}), 0.02 + 0.96 * 0.5 * std::erfc(1.0 / std::sqrt(2.0)), 1e-15);
  // Uniform prior: the target level's mean is the mean over cells of max(0, (0.25 - a) / b).
  const double expect = ((0.75 / 2 + 0.75 / 4) + (0.25 / 2 + 0.25 / 4)) / 4;
  EXPECT_NEAR(q.estimate().level.mean, expect, 1e-15);
}

}  // namespace
