// Presenting a stimulus with honest timing: content frames at the stimulus rate (30 Hz by
// default) on whatever the display refreshes at, each held for the right number of refreshes,
// every flip timed, late frames counted so the caller can flag and repeat the trial.
#pragma once

#include <functional>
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

// Shows the whole track once. Flip deadlines are kept on the display's clock; a frame whose flip
// comes late is shown late (never skipped) and counted.
PresentationReport present(Window& window, Renderer& renderer, const Track& track, const PresentOptions& options = {});

}  // namespace ballistic::display
