// QUEST+ beside the Levitt staircases on the same simulated observers and trial budgets: the
// threshold's bias and RMSE at each budget (bench/adaptive_scenarios.h holds the scenarios).
// Each method is read two ways: by its own estimate (the staircase's reversals, QUEST+'s
// posterior mean), and, for yes/no, as study reports read every method, by fitting the
// signal-detection model to the run's trials and catch trials (threshold at d' = 0.25); then
// QUEST+'s own RMSE over the staircase's as a report reads it, budget by budget.
// Run: build/quest_vs_levitt [--runs N] [--seed S] [--only TEXT]
//   --runs N   runs per scenario instead of each scenario's own (an RMSE ratio from R runs
//              varies by about 1/sqrt(R): 7 % at 200, 2 % at 2000)
//   --seed S   the first run's seed instead of each scenario's own
//   --only T   the scenarios whose name contains T
#include <charconv>
#include <cstdint>
#include <cmath>
#include <cstdio>
#include <string>
#include <string_view>

#include "adaptive_scenarios.h"

namespace {

using namespace ballistic;

void row(const char* label, int trials, const staircase::BudgetSummary& levitt, const staircase::BudgetSummary& quest) {
  std::printf("  %-10s %-6d %+.4f / %-11.4f %+.4f / %-11.4f %.2f\n", label, trials, levitt.bias, levitt.rmse, quest.bias, quest.rmse,
              quest.rmse / levitt.rmse);
}

bool positive_integer(std::string_view text, long long& out) {
  auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
  return ec == std::errc() && end == text.data() + text.size() && out > 0;
}

}  // namespace

int main(int argc, char** argv) {
  long long runs = 0, seed = 0;
  std::string only;
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    const bool has_value = i + 1 < argc;
    if (arg == "--runs" && has_value && positive_integer(argv[i + 1], runs) && runs <= 1000000) {
      ++i;
    } else if (arg == "--seed" && has_value && positive_integer(argv[i + 1], seed)) {
      ++i;
    } else if (arg == "--only" && has_value) {
      only = argv[++i];
    } else {
      std::fprintf(stderr, "quest_vs_levitt: bad argument '%s' (usage: quest_vs_levitt [--runs N] [--seed S] [--only TEXT])\n", argv[i]);
      return 2;
    }
  }
  for (scenarios::Scenario sc :
       {scenarios::weibull_2afc(), scenarios::paper_yes_no(false), scenarios::paper_yes_no(true),
        scenarios::paper_yes_no(true, staircase::QuestSelection::MinVariance),
        scenarios::paper_yes_no(true, staircase::QuestSelection::MinVariance, true)}) {
    if (!only.empty() && sc.name.find(only) == std::string::npos) continue;
    if (runs > 0) sc.options.runs = static_cast<int>(runs);
    if (seed > 0) sc.options.seed = static_cast<std::uint64_t>(seed);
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
