// QUEST+ against a well-set Levitt staircase on the same simulated observer and trial budgets
// (issue 16): a 2AFC Weibull observer at its 79.4 % level. The scenario lives in
// bench/adaptive_scenarios.h, which bench/quest_vs_levitt prints with the others.
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "adaptive_scenarios.h"

namespace {

using namespace ballistic::staircase;

void print(const char* method, const std::vector<BudgetSummary>& rows) {
  for (const BudgetSummary& r : rows)
    std::printf("%-12s %3d trials: bias %+.4f  sd %.4f  rmse %.4f  (%d runs)\n", method, r.trials, r.bias, r.sd, r.rmse, r.runs);
}

TEST(QuestPlusConvergence, BeatsAWellSetThreeDownStaircaseOnA2afcWeibullObserver) {
  const auto sc = ballistic::scenarios::weibull_2afc();
  ASSERT_EQ(sc.budgets, (std::vector<int>{16, 32, 48, 64}));
  const auto levitt = simulate_budgets(sc.levitt, sc.observer, sc.truth, sc.budgets, sc.options);
  const auto quest = simulate_budgets(sc.quest, sc.observer, sc.truth, sc.budgets, sc.options);
  print("1-up-3-down", levitt);
  print("QUEST+", quest);
  EXPECT_LE(quest[1].rmse, 0.6 * levitt[1].rmse);  // at 32 trials
  EXPECT_LE(quest[2].rmse, levitt[3].rmse);        // QUEST+ at 48 trials, the staircase at 64
  EXPECT_EQ(quest[1].runs, 1000);
}

}  // namespace
