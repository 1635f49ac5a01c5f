// QUEST+ against Levitt staircases on the same simulated observers and trial budgets (issue 16):
// a 2AFC Weibull observer at its 79.4 % level, and the paper's yes/no observer at d' = 0.25. The
// scenarios live in bench/adaptive_scenarios.h, which bench/quest_vs_levitt prints.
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

// Study 1 reads a staircase's participant by fitting the sdt model to the trials and catch
// trials (the report's fit), learning the criterion from the catch trials. QUEST+, not told the
// criterion either, reads its posterior. At 100 trials QUEST+'s RMSE is at most 0.7 of that.
// (At 200 it is 0.75: the catch trials' information about the criterion bounds both.)
TEST(QuestPlusConvergence, BeatsTheStudy1StaircaseAsTheStudyReadsItAt100Trials) {
  auto sc = ballistic::scenarios::paper_yes_no(true);
  sc.budgets = {100};
  const auto levitt = simulate_budgets(sc.levitt, sc.observer, sc.truth, sc.budgets, sc.options, ballistic::scenarios::study_fit);
  const auto quest = simulate_budgets(sc.quest, sc.observer, sc.truth, sc.budgets, sc.options);
  print("study-1 fit", levitt);
  print("QUEST+", quest);
  EXPECT_EQ(levitt[0].runs, sc.options.runs);
  EXPECT_LE(quest[0].rmse, 0.7 * levitt[0].rmse);
}

// As the study-1 example runs it: its four conditions share their catch trials (about 343 behind
// each condition's 200 test trials), and QUEST+ picks levels by least expected posterior variance
// of the threshold (examples/study1-quest.toml). At 50 and 100 trials its RMSE is at most 0.7 of
// the staircase's as the study reads it. (At 200 it is 0.69-0.72 depending on the seed: both
// methods are then near the bound the catch trials set on reading the criterion.)
TEST(QuestPlusConvergence, BeatsTheStudy1StaircaseWithStudy1sSharedCatchTrials) {
  auto sc = ballistic::scenarios::paper_yes_no(true, QuestSelection::MinVariance, true);
  sc.budgets = {50, 100};
  const auto levitt = simulate_budgets(sc.levitt, sc.observer, sc.truth, sc.budgets, sc.options, ballistic::scenarios::study_fit);
  const auto quest = simulate_budgets(sc.quest, sc.observer, sc.truth, sc.budgets, sc.options);
  print("study-1 fit", levitt);
  print("QUEST+", quest);
  EXPECT_LE(quest[0].rmse, 0.7 * levitt[0].rmse);
  EXPECT_LE(quest[1].rmse, 0.7 * levitt[1].rmse);
}

}  // namespace
