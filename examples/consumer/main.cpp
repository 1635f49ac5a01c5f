// Runs a 1-up-3-down staircase against a simulated 2AFC observer, fits a cumulative normal to
// its trials and prints the threshold beside the observer's true one. Exits 1 if the fit fails.
#include <cstdio>
#include <random>
#include <vector>

#include <ballistic/analysis.h>
#include <ballistic/staircase.h>

int main() {
  using namespace ballistic;
  staircase::StaircaseConfig config;
  config.rule = {3, 1};
  config.start = 1.0;
  config.steps = {0.2, 0.1, 0.05};
  config.min_level = 0.0;
  config.max_reversals = 0;
  config.max_trials = 150;
  config.termination = staircase::Termination::Trials;
  const staircase::Observer observer(staircase::PsychometricFunction{core::Family::CumulativeNormal, 0.5, 0.15, 0.5, 0.02});

  std::mt19937_64 rng(1);
  staircase::Staircase stair(config);
  std::vector<double> levels;
  std::vector<int> responses;
  while (!stair.finished()) {
    const double level = stair.level();
    const bool correct = observer.respond(level, rng).positive;
    levels.push_back(level);
    responses.push_back(correct);
    stair.update(correct);
  }

  analysis::FitOptions options;
  options.family = core::Family::CumulativeNormal;
  options.task = core::Task::TwoInterval;
  const analysis::FitResult fit = analysis::fit(analysis::Data::trials(levels, responses), options);
  const double p = stair.target_probability();
  const double fitted = analysis::threshold(fit, analysis::Target::probability(p));
  std::printf("%d trials; staircase estimate %.3f; fitted threshold at p = %.3f: %.3f; true %.3f\n", stair.trials(),
              stair.estimate().mean, p, fitted, observer.level_for(p, 0.0, 2.0));
  return fit.converged ? 0 : 1;
}
