// Presenting a stimulus with honest timing: content frames at the stimulus rate (30 Hz by
// default) on whatever the display refreshes at, each held for the right number of refreshes,
// every flip timed, late frames counted so the caller can flag and repeat the trial.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "ballistic/display/renderer.h"
#include "ballistic/display/window.h"

namespace ballistic::display {

// The display clock (s) and a wait until a time on it. Empty: GLFW's clock and a real sleep;
// tests give a simulated pair, so that what they measure does not depend on the machine's load.
struct PresentClock {
  std::function<double()> now;
  std::function<void(double)> wait_until;
};

struct PresentOptions {
  double content_rate = 30.0;   // Hz
  double refresh_rate = 0.0;    // Hz; 0: the window's
  // Called before each content frame's flip with its index: tests delay frames here.
  std::function<void(int)> before_flip;
  PresentClock clock;
};

struct PresentationReport {
  int content_frames = 0;       // frames of content shown
  int refreshes = 0;            // display refreshes they were held for
  int late_frames = 0;          // flipped more than half a refresh after their deadline
  double duration = 0;          // s, first flip to the end of the last frame's hold
  double refresh_interval = 0;  // s
  std::vector<double> flip_times;  // s since the first flip, one per content frame
};

// Whether the display can present content at `content_rate` Hz. present() holds each content
// frame for a whole number of refreshes, so the content rate must be the refresh rate over a
// whole number (within 1 %), and drawing and flipping a frame must keep up with it.
// `draw_frame` draws one frame as a stimulus would be drawn and flips; it is called once to warm
// up, then `frames` times, each timed on `clock` (empty: GLFW's).
struct TimingCheck {
  double refresh_rate = 0;    // Hz
  int hold = 0;               // refreshes per content frame
  double presented_rate = 0;  // refresh_rate / hold: the rate present() shows content at, Hz
  double drawn_rate = 0;      // frames drawn and flipped per second (from the median frame), Hz
  std::string problem;        // empty when the content can be presented; else why not, one line
  bool ok() const { return problem.empty(); }
};
TimingCheck check_timing(double content_rate, double refresh_rate, const std::function<void()>& draw_frame, int frames = 30,
                         const PresentClock& clock = {});

// Shows the whole track once. Flip deadlines are kept on the display's clock; a frame whose flip
// comes late is shown late (never skipped) and counted.
PresentationReport present(Window& window, Renderer& renderer, const Track& track, const PresentOptions& options = {});

}  // namespace ballistic::display
