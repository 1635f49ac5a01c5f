// Simulated staircase trials per second: one observer response and one staircase update each.
// And QUEST+ on the grid of PsychoPy issue #4305 (100 stimuli x 50 thresholds x 50 slopes x 6
// lapse rates, Weibull, 2AFC): one update plus the next stimulus's selection, on one core and two.
// Run: build/bench_staircase
#include <cmath>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "ballistic/staircase/observer.h"
#include "ballistic/staircase/quest_plus.h"
#include "ballistic/staircase/staircase.h"

namespace {

using namespace ballistic::staircase;
using namespace ballistic::core;

StaircaseConfig config() {
  StaircaseConfig c;
  c.rule = {3, 1};
  c.start = 0.9;
  c.steps = {0.16, 0.08, 0.04};
  c.max_reversals = 1 << 30;  // never finishes inside the loop
  return c;
}

void run(benchmark::State& state, const Observer& observer) {
  std::mt19937_64 rng(1);
  Staircase s(config());
  int n = 0;
  for (auto _ : state) {
    s.update(observer.respond(s.level(), rng).positive);
    if (++n == 4096) {  // a fresh staircase now and then keeps the history small, as in real runs
      state.PauseTiming();
      s = Staircase(config());
      n = 0;
      state.ResumeTiming();
    }
  }
  state.SetItemsProcessed(state.iterations());
}

void Psychometric(benchmark::State& s) { run(s, Observer(PsychometricFunction{Family::CumulativeNormal, 0.5, 0.2, 0.5, 0.02})); }
void SignalDetection2afc(benchmark::State& s) { run(s, parse_observer("sdt2afc:alpha=0.3,beta=1")); }
void SignalDetectionYesNo(benchmark::State& s) { run(s, parse_observer("sdtyn:alpha=0.3,beta=1,c=1")); }

std::vector<double> log_grid(double first, double last, int count) {
  std::vector<double> v = linear_grid(std::log10(first), std::log10(last), count);
  for (double& x : v) x = std::pow(10.0, x);
  return v;
}

// The grid of PsychoPy #4305: coherences from 0.02 to 1, thresholds 0.01-1.5 and slopes 0.15-20
// (log-spaced), lapse rates 0-0.05, guess 0.5, linear Weibull.
QuestPlusConfig psychopy_4305(int threads) {
  QuestPlusConfig c;
  c.stimuli = log_grid(0.02, 1.0, 100);
  c.threshold.values = log_grid(0.01, 1.5, 50);
  c.slope.values = log_grid(0.15, 20.0, 50);
  c.guess.values = {0.5};
  c.lapse.values = linear_grid(0.0, 0.05, 6);
  c.max_trials = 1 << 30;
  c.threads = threads;
  return c;
}

// One update and the selection that follows it, against the simulated participant
// (threshold 0.13, slope 6.35, lapse 0.02); a fresh controller every 64 trials, as in a run.
void QuestPlusUpdateAndSelect(benchmark::State& state) {
  const QuestPlusConfig config = psychopy_4305(static_cast<int>(state.range(0)));
  const Observer observer(PsychometricFunction{Family::Weibull, 0.13, 6.35, 0.5, 0.02});
  std::mt19937_64 rng(1);
  QuestPlus q(config);
  int n = 0;
  for (auto _ : state) {
    q.update(observer.respond(q.level(), rng).positive);
    benchmark::DoNotOptimize(q.level());
    if (++n == 64) {
      state.PauseTiming();
      q = QuestPlus(config);
      n = 0;
      state.ResumeTiming();
    }
  }
  state.SetItemsProcessed(state.iterations());
}

}  // namespace

BENCHMARK(QuestPlusUpdateAndSelect)->ArgName("threads")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);
BENCHMARK(Psychometric);
BENCHMARK(SignalDetection2afc);
BENCHMARK(SignalDetectionYesNo);
BENCHMARK_MAIN();
