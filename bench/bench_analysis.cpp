// One psychometric fit (7 levels, 2AFC) and a 1000-sample bootstrap with refits; the paper's
// metric of one jump with a gravity error (what a gravity trial's log costs: achieved_gravity),
// on built-in jump 1 and on CMU jump 1 from ../shared when present.
// Run: build/bench_analysis
#include <filesystem>

#include <benchmark/benchmark.h>

#include "ballistic/analysis/bootstrap.h"
#include "ballistic/analysis/metric.h"
#include "ballistic/stimulus/bvh.h"
#include "ballistic/stimulus/perturb.h"
#include "ballistic/stimulus/synthetic.h"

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

// `source` with gravity -12 m/s^2 in its flight, then the metric of it.
void Metric(benchmark::State& state, const ballistic::stimulus::Motion& source) {
  using namespace ballistic::stimulus;
  Motion modified;
  StimulusWorkspace ws;
  apply_error(prepare_source(source), ErrorSpec::gravity_error(-12.0), modified, ws);
  for (auto _ : state) benchmark::DoNotOptimize(evaluate_metric(modified));
  state.SetLabel(std::to_string(modified.frames) + " frames x " + std::to_string(modified.skeleton.channel_count) + " channels");
}

void MetricBuiltin(benchmark::State& state) { Metric(state, ballistic::stimulus::builtin_jump(1)); }

void MetricCmu(benchmark::State& state) {
  const std::filesystem::path clip = std::filesystem::path(BALLISTIC_SHARED_DIR) / "data/mocap/cmu_01_01_jump01.bvh";
  if (!std::filesystem::exists(clip)) {
    state.SkipWithError("no CMU clip in ../shared");
    return;
  }
  Metric(state, ballistic::stimulus::read_bvh(clip));
}

}  // namespace

BENCHMARK(Fit)->Unit(benchmark::kMicrosecond);
BENCHMARK(Bootstrap1000)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(MetricBuiltin)->Unit(benchmark::kMicrosecond);
BENCHMARK(MetricCmu)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
