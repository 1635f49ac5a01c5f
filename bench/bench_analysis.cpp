// One psychometric fit (7 levels, 2AFC) and a 1000-sample bootstrap with refits.
// Run: build/bench_analysis
#include <benchmark/benchmark.h>

#include "ballistic/analysis/bootstrap.h"

namespace {

using namespace ballistic::analysis;
using namespace ballistic::core;

Data data() {
  return Data::grouped({0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.6}, {15, 17, 21, 25, 28, 29, 30}, {30, 30, 30, 30, 30, 30, 30});
}

void Fit(benchmark::State& state) {
  const Data d = data();
  FitOptions o;
  for (auto _ : state) benchmark::DoNotOptimize(fit(d, o));
}

void Bootstrap1000(benchmark::State& state) {
  const Data d = data();
  FitOptions o;
  const FitResult r = fit(d, o);
  BootstrapOptions b;
  b.threads = static_cast<int>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(bootstrap(d, o, r, b));
}

}  // namespace

BENCHMARK(Fit)->Unit(benchmark::kMicrosecond);
BENCHMARK(Bootstrap1000)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_MAIN();
