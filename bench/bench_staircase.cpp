// Simulated staircase trials per second: one observer response and one staircase update each.
// Run: build/bench_staircase
#include <random>

#include <benchmark/benchmark.h>

#include "ballistic/staircase/observer.h"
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

}  // namespace

BENCHMARK(Psychometric);
BENCHMARK(SignalDetection2afc);
BENCHMARK(SignalDetectionYesNo);
BENCHMARK_MAIN();
