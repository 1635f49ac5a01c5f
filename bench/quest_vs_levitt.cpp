// QUEST+ beside the Levitt staircases on the same simulated observers and trial budgets: the
// threshold's bias and RMSE at each budget (bench/adaptive_scenarios.h holds the scenarios).
// Each method is read two ways: by its own estimate (the staircase's reversals, QUEST+'s
// posterior mean), and, for yes/no, as study reports read every method, by fitting the
// signal-detection model to the run's trials and catch trials (threshold at d' = 0.25); then
// QUEST+'s own RMSE over the staircase's as a report reads it, budget by budget.
// Run: build/quest_vs_levitt
#include <cmath>
#include <cstdio>

#include "adaptive_scenarios.h"

namespace {

using namespace ballistic;

void row(const char* label, int trials, const staircase::BudgetSummary& levitt, const staircase::BudgetSummary& quest) {
  std::printf("  %-10s %-6d %+.4f / %-11.4f %+.4f / %-11.4f %.2f\n", label, trials, levitt.bias, levitt.rmse, quest.bias, quest.rmse,
              quest.rmse / levitt.rmse);
}

}  // namespace

int main() {
  for (const scenarios::Scenario& sc :
       {scenarios::weibull_2afc(), scenarios::paper_yes_no(false), scenarios::paper_yes_no(true),
        scenarios::paper_yes_no(true, staircase::QuestSelection::MinVariance),
        scenarios::paper_yes_no(true, staircase::QuestSelection::MinVariance, true)}) {
    std::printf("%s: true level %.4f, %d runs%s\n", sc.name.c_str(), sc.truth, sc.options.runs,
                sc.options.catch_proportion > 0 ? ", catch trials not counted" : "");
    std::printf("  %-10s %-6s %-20s %-20s %s\n", "read by", "trials", "Levitt bias / rmse", "QUEST+ bias / rmse", "rmse ratio");
    const auto levitt = staircase::simulate_budgets(sc.levitt, sc.observer, sc.truth, sc.budgets, sc.options);
    const auto quest = staircase::simulate_budgets(sc.quest, sc.observer, sc.truth, sc.budgets, sc.options);
    for (std::size_t b = 0; b < sc.budgets.size(); ++b) row("own", sc.budgets[b], levitt[b], quest[b]);
    if (sc.options.catch_proportion > 0) {
      const auto levitt_fit = staircase::simulate_budgets(sc.levitt, sc.observer, sc.truth, sc.budgets, sc.options, scenarios::study_fit);
      const auto quest_fit = staircase::simulate_budgets(sc.quest, sc.observer, sc.truth, sc.budgets, sc.options, scenarios::study_fit);
      for (std::size_t b = 0; b < sc.budgets.size(); ++b) row("study fit", sc.budgets[b], levitt_fit[b], quest_fit[b]);
      // QUEST+ read by its posterior against the staircase read as a study's report reads it.
      std::printf("  QUEST+ posterior rmse / staircase study-fit rmse:");
      for (std::size_t b = 0; b < sc.budgets.size(); ++b) std::printf("  %d trials %.2f", sc.budgets[b], quest[b].rmse / levitt_fit[b].rmse);
      std::printf("\n");
    }
    std::printf("\n");
  }
}
