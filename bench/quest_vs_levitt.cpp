// QUEST+ beside the Levitt staircases on the same simulated observers and trial budgets: the
// threshold's bias, SD and RMSE at each budget (bench/adaptive_scenarios.h holds the scenarios).
// Run: build/quest_vs_levitt
#include <cstdio>

#include "adaptive_scenarios.h"

int main() {
  using namespace ballistic;
  for (const scenarios::Scenario& sc :
       {scenarios::weibull_2afc(), scenarios::paper_yes_no(false), scenarios::paper_yes_no(true)}) {
    std::printf("%s: true level %.4f, %d runs%s\n", sc.name, sc.truth, sc.options.runs,
                sc.options.catch_proportion > 0 ? ", catch trials not counted" : "");
    std::printf("  %-8s %-24s %-24s %s\n", "trials", "Levitt bias / rmse", "QUEST+ bias / rmse", "rmse ratio");
    const auto levitt = staircase::simulate_budgets(sc.levitt, sc.observer, sc.truth, sc.budgets, sc.options);
    const auto quest = staircase::simulate_budgets(sc.quest, sc.observer, sc.truth, sc.budgets, sc.options);
    for (std::size_t b = 0; b < sc.budgets.size(); ++b)
      std::printf("  %-8d %+.4f / %-15.4f %+.4f / %-15.4f %.2f\n", sc.budgets[b], levitt[b].bias, levitt[b].rmse, quest[b].bias,
                  quest[b].rmse, quest[b].rmse / levitt[b].rmse);
    std::printf("\n");
  }
}
