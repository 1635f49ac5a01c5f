// The simulated observers, staircases and QUEST+ grids that issue 16 compares, in one place:
// bench/quest_vs_levitt prints them, tests/staircase/quest_plus_convergence_test asserts them.
#pragma once

#include <cmath>
#include <exception>
#include <string>
#include <vector>

#include "ballistic/analysis/fit.h"

#include "ballistic/core/paper.h"
#include "ballistic/staircase/observer.h"
#include "ballistic/staircase/quest_plus.h"
#include "ballistic/staircase/simulation.h"
#include "ballistic/staircase/staircase.h"

namespace ballistic::scenarios {

struct Scenario {
  std::string name;
  staircase::Observer observer;
  double truth;  // the level each method estimates
  staircase::StaircaseConfig levitt;
  staircase::QuestPlusConfig quest;
  staircase::SimulationOptions options;
  std::vector<int> budgets;
};

// A 2AFC Weibull observer (threshold 0.5, slope 3.5, lapse 0.02) at its 79.4 % level. The
// staircase: 1-up-3-down from twice the threshold, steps halving over the first reversals, the
// mean of the last six reversals. QUEST+: 40 stimuli x 20 thresholds x 20 slopes x 3 lapse rates.
inline Scenario weibull_2afc() {
  using namespace staircase;
  const Observer observer(PsychometricFunction{core::Family::Weibull, 0.5, 3.5, 0.5, 0.02});
  StaircaseConfig s;
  s.rule = {3, 1};
  s.start = 1.0;
  s.steps = {0.2, 0.1, 0.05};
  s.min_level = 0.0;
  s.max_level = 2.0;
  s.max_reversals = 0;
  s.max_trials = 64;
  s.termination = Termination::Trials;
  s.discard_reversals = 0;
  s.estimate_reversals = 6;
  QuestPlusConfig q;
  q.stimuli = linear_grid(0.05, 2.0, 40);
  q.threshold.values = linear_grid(0.1, 1.5, 20);
  q.slope.values = linear_grid(1.0, 6.0, 20);
  q.guess.values = {0.5};
  q.lapse.values = {0.0, 0.02, 0.04};
  q.target_probability = 0.794;
  q.max_trials = 64;
  SimulationOptions o;
  o.runs = 1000;
  o.seed = 16;
  return {"2AFC Weibull, 79.4 % level", observer, observer.level_for(0.794, 0.01, 5.0), s, q, o, {16, 32, 48, 64}};
}

// In the study-1 example, 30 % of all trials are catch trials and the four conditions share them,
// so the report reads one condition's 200 test trials with about 343 catch trials: as a share of
// one condition's trials, this.
inline constexpr double kStudy1CatchShare = 0.3 / (0.3 + 0.7 / 4);

// The paper's V_accel line (d' = -0.25 + 2.32 |E|) as a yes/no observer with criterion 0.5, at
// d' = 0.25, with 30 % catch trials (as if the condition had its own) or, `shared_catch`, the
// study-1 example's share (kStudy1CatchShare). The staircase is the study-1 example's for V_accel (Kaernbach's
// 1-up/1-down aimed at P("error") = 0.40, which is d' = 0.25 for this criterion: it is told the
// criterion). QUEST+ over the sdt-line model is told it too (criterion 0.5 alone) and learns the
// intercept and slope; `unknown_criterion` gives it a grid of criteria to learn from the catch
// trials (and the trials it may place at level 0); `selection` picks its objective.
inline Scenario paper_yes_no(bool unknown_criterion, staircase::QuestSelection selection = staircase::QuestSelection::MinEntropy,
                             bool shared_catch = false) {
  using namespace staircase;
  SignalDetection sdt = paper_observer(core::PaperCondition::VerticalAcceleration);
  sdt.criterion = 0.5;
  StaircaseConfig s;
  s.rule = {1, 1};
  s.start = 0.6;
  s.up_steps = {0.1, 0.05, 0.03};
  s.down_steps = {0.15, 0.075, 0.045};
  s.min_level = 0.0;
  s.max_level = 1.2;
  s.max_reversals = 0;
  s.max_trials = 200;
  s.termination = Termination::Trials;
  QuestPlusConfig q;
  q.family = core::Family::SignalDetectionLinear;
  q.stimuli = linear_grid(0.0, 1.2, 49);
  q.threshold.values = linear_grid(-1.0, 0.5, 31);  // intercepts
  q.slope.values = linear_grid(0.25, 5.0, 39);
  q.guess.values = unknown_criterion ? linear_grid(-0.5, 1.5, 9) : std::vector<double>{0.5};  // criteria
  q.lapse.values = {0.02};
  q.target_dprime = 0.25;
  q.selection = selection;
  q.max_trials = 200;
  SimulationOptions o;
  o.runs = 200;
  o.seed = 2003;
  o.catch_proportion = shared_catch ? kStudy1CatchShare : 0.3;
  std::string name = std::string("paper yes/no V_accel, criterion ") + (unknown_criterion ? "learnt" : "told");
  if (selection == QuestSelection::MinVariance) name += ", QUEST+ min-variance";
  if (shared_catch) name += ", study 1's shared catch trials";
  return {name, Observer(sdt), (0.25 + 0.25) / 2.32, s, q, o, {50, 100, 200}};
}

// How study reports read one participant's yes/no run: the family of highest likelihood among the
// report's (power-law sdt, the sdt line, Weibull; report.cpp's fitting_for) fitted to its trials,
// catch trials at level 0, the threshold at d' = 0.25; NaN while the data cannot be fitted.
inline double study_fit(const staircase::Controller&, const std::vector<staircase::SimulatedTrial>& trials) {
  std::vector<double> level;
  std::vector<int> response;
  for (const auto& t : trials) {
    level.push_back(t.level);
    response.push_back(t.positive);
  }
  try {
    analysis::FitOptions o;
    o.task = core::Task::YesNo;
    const analysis::Target target = analysis::Target::dprime(0.25);
    const std::vector<core::Family> report_families = {core::Family::SignalDetection, core::Family::SignalDetectionLinear,
                                                       core::Family::Weibull};
    return analysis::threshold(analysis::fit_best(analysis::Data::trials(level, response), o, report_families, &target), target);
  } catch (const std::exception&) {
    return NAN;
  }
}

}  // namespace ballistic::scenarios
