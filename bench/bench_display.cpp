// Offscreen frames per second at 1280x720 with shadows, 4-sample motion blur and 4x MSAA on
// this machine's renderer (Mesa llvmpipe here). Run: xvfb-run -a build/bench_display
#include <cstdlib>

#include <benchmark/benchmark.h>

#include "ballistic/display/offscreen.h"
#include "ballistic/display/renderer.h"
#include "ballistic/stimulus/synthetic.h"

namespace {

using namespace ballistic::display;

void Frame(benchmark::State& state) {
  static Offscreen context;  // a current GL context for the renderer
  (void)context;
  SceneOptions o;
  o.mode = state.range(0) ? Mode::Sphere : Mode::Human;
  o.blur_samples = static_cast<int>(state.range(1));
  Renderer r(1280, 720, o);
  const Track track = make_track(ballistic::builtin_jump(1));
  std::vector<std::uint8_t> pixels;
  double t = 1.3;
  for (auto _ : state) {
    r.draw(track, t);
    r.read_rgb(pixels);  // waits for the frame to finish
    t += 1.0 / 30;
    if (t > 1.7) t = 1.3;
  }
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

}  // namespace

BENCHMARK(Frame)->ArgNames({"sphere", "blur"})->Args({0, 4})->Args({1, 4})->Args({0, 1})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_MAIN();
