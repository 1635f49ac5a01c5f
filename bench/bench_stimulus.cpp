// Time to generate one stimulus (apply_error on a prepared 120 Hz source jump), per error
// variety. Uses CMU jump 1 from ../shared when present, otherwise built-in jump 1.
// Run: build/bench/bench_stimulus
#include <filesystem>

#include <benchmark/benchmark.h>

#include "ballistic/stimulus/bvh.h"
#include "ballistic/stimulus/perturb.h"
#include "ballistic/stimulus/synthetic.h"

namespace {

const ballistic::stimulus::SourceJump& source() {
  static const ballistic::stimulus::SourceJump s = [] {
    const std::filesystem::path clip = std::filesystem::path(BALLISTIC_SHARED_DIR) / "data/mocap/cmu_01_01_jump01.bvh";
    return ballistic::stimulus::prepare_source(std::filesystem::exists(clip) ? ballistic::stimulus::read_bvh(clip) : ballistic::stimulus::builtin_jump(1));
  }();
  return s;
}

void run(benchmark::State& state, ballistic::stimulus::ErrorSpec spec) {
  ballistic::stimulus::Motion out;
  ballistic::stimulus::StimulusWorkspace ws;
  for (auto _ : state) {
    ballistic::stimulus::apply_error(source(), spec, out, ws);
    benchmark::DoNotOptimize(out.values.data());
  }
  state.SetLabel(std::to_string(source().motion.frames) + " frames x " +
                 std::to_string(source().motion.skeleton.channel_count) + " channels");
}

void Horizontal(benchmark::State& s) { run(s, ballistic::stimulus::ErrorSpec::horizontal_error(0.2)); }
void Vertical(benchmark::State& s) { run(s, ballistic::stimulus::ErrorSpec::vertical_error(0.2)); }
void Gravity(benchmark::State& s) { run(s, ballistic::stimulus::ErrorSpec::gravity_error(-12.0)); }
void Composite(benchmark::State& s) { run(s, ballistic::stimulus::ErrorSpec::composite_error(0.1, 0.1)); }
void PrepareSource(benchmark::State& state) {
  const ballistic::stimulus::Motion m = source().motion;
  for (auto _ : state) benchmark::DoNotOptimize(ballistic::stimulus::prepare_source(m));
}

}  // namespace

BENCHMARK(Horizontal)->Unit(benchmark::kMicrosecond);
BENCHMARK(Vertical)->Unit(benchmark::kMicrosecond);
BENCHMARK(Gravity)->Unit(benchmark::kMicrosecond);
BENCHMARK(Composite)->Unit(benchmark::kMicrosecond);
BENCHMARK(PrepareSource)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
