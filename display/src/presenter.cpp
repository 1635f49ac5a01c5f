#include "ballistic/display/presenter.h"

#include "ballistic/display/pacing.h"

#include <GLFW/glfw3.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cmath>
#include <thread>

namespace ballistic::display {

TimingCheck check_timing(double content_rate, double refresh_rate, const std::function<void()>& draw_frame, int frames,
                         const PresentClock& clock) {
  TimingCheck t;
  t.refresh_rate = refresh_rate;
  t.hold = refreshes_per_frame(refresh_rate, content_rate);
  t.presented_rate = refresh_rate / t.hold;
  const auto now = [&clock] { return clock.now ? clock.now() : glfwGetTime(); };
  draw_frame();  // warm-up: shader variants compile on the first draws
  std::vector<double> took(static_cast<std::size_t>(std::max(1, frames)));
  for (double& d : took) {
    const double start = now();
    draw_frame();
    d = now() - start;
  }
  std::nth_element(took.begin(), took.begin() + took.size() / 2, took.end());
  const double median = took[took.size() / 2];
  t.drawn_rate = median > 0 ? 1.0 / median : INFINITY;
  t.problem = rate_problem(content_rate, refresh_rate);
  char why[256] = "";
  if (t.problem.empty() && t.drawn_rate < 0.95 * content_rate)
    std::snprintf(why, sizeof why, "a frame takes %.1f ms to draw and flip, %.0f frames/s, below the content's %.1f Hz (a smaller window, "
                  "fewer blur_samples, less msaa or a smaller shadow_size draw faster)", 1e3 * median, t.drawn_rate, content_rate);
  if (t.problem.empty()) t.problem = why;
  return t;
}

PresentationReport present(Window& window, Renderer& renderer, const Track& track, const PresentOptions& o) {
  PresentationReport rep;
  const double refresh = o.refresh_rate > 0 ? o.refresh_rate : window.refresh_rate();
  const double ri = 1.0 / refresh;
  rep.refresh_interval = ri;
  const int hold = refreshes_per_frame(refresh, o.content_rate);
  const int frames = static_cast<int>(std::floor(track.duration() * o.content_rate + 1e-9)) + 1;
  rep.flip_times.reserve(frames);
  const int w = window.width(), h = window.height();
  const auto now = [&o] { return o.clock.now ? o.clock.now() : glfwGetTime(); };
  const auto sleep_until = [&](double t) {
    if (o.clock.wait_until) return o.clock.wait_until(t);
    const double wait = t - now();
    if (wait > 0) std::this_thread::sleep_for(std::chrono::duration<double>(wait));
  };
  // Warm up: the driver compiles its shader variants on the first draws; do that before the
  // clock starts, not during the first frames.
  renderer.draw(track, 0.0);
  renderer.draw(track, track.duration());
  double origin = 0, first = 0;  // the refresh grid's origin; the first flip
  int slot = 0;                  // refreshes since the origin
  for (int f = 0; f < frames; ++f) {
    renderer.draw(track, f / o.content_rate);
    renderer.blit_to_screen(w, h);
    if (o.before_flip) o.before_flip(f);
    // Flip at this frame's deadline on the refresh grid (vsync waits for the refresh too where
    // the display has one; under Xvfb the sleep keeps the grid).
    const double deadline = origin + slot * ri;
    if (f > 0) sleep_until(deadline);
    window.swap();
    const double flip = now();
    if (f == 0) {
      origin = first = flip;
    } else if (flip - deadline > 0.5 * ri) {
      ++rep.late_frames;
      origin += std::round((flip - deadline) / ri) * ri;  // later frames keep their holds
    }
    rep.flip_times.push_back(flip - first);
    slot += hold;
    window.poll();
  }
  sleep_until(origin + slot * ri);  // the last frame is held too
  rep.content_frames = frames;
  rep.refreshes = frames * hold;
  rep.duration = now() - first;
  return rep;
}

}  // namespace ballistic::display
