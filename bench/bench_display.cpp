// Offscreen frames per second at 1280x720 on this machine's OpenGL (Mesa's llvmpipe, software,
// two cores, under Xvfb in CI). The goal: at least 120 frames per second with shadows, motion
// blur and 4x MSAA as drawn by default (2 slices of the 1/40 s exposure), so that presentation
// never waits on drawing. Each iteration is a
// finished frame (glFinish); with read:1 it also copies the whole frame to memory, as offscreen
// capture does.
// Run: xvfb-run -a -s "-screen 0 1280x720x24 -noreset" build/bench_display
#include <benchmark/benchmark.h>

#include "ballistic/display/offscreen.h"
#include "ballistic/display/renderer.h"
#include "ballistic/stimulus/synthetic.h"

namespace {

using namespace ballistic::display;

// Arguments: sphere (0/1), blur samples, msaa, shadows (0/1), read the whole frame back (0/1).
void Frame(benchmark::State& state) {
  static Offscreen context;  // a current GL context for the renderer
  (void)context;
  SceneOptions o;
  o.mode = state.range(0) ? Mode::Sphere : Mode::Human;
  o.blur_samples = static_cast<int>(state.range(1));
  o.msaa = static_cast<int>(state.range(2));
  o.shadows = state.range(3) != 0;
  const bool read_all = state.range(4) != 0;
  Renderer r(1280, 720, o);
  const Track track = make_track(ballistic::stimulus::builtin_jump(1));
  std::vector<std::uint8_t> pixels;
  double t = 1.3;  // through take-off, flight and landing
  for (auto _ : state) {
    r.draw(track, t);
    if (read_all) r.read_rgb(pixels);
    else r.finish();
    t += 1.0 / 30;
    if (t > 1.9) t = 1.3;
  }
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

}  // namespace

BENCHMARK(Frame)
    ->ArgNames({"sphere", "blur", "msaa", "shadows", "read"})
    ->Args({0, 2, 4, 1, 0})  // the goal: the defaults
    ->Args({0, 2, 4, 1, 1})
    ->Args({1, 2, 4, 1, 0})
    ->Args({0, 4, 4, 1, 0})
    ->Args({0, 1, 4, 1, 0})
    ->Args({0, 1, 0, 0, 0})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(2.0);
BENCHMARK_MAIN();
