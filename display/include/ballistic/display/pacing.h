// Content frames on a display's refreshes when the display says when each refresh comes (a
// browser's animation frames): which content frame each refresh shows, each held for a whole
// number of refreshes, a late one shown late (never skipped) and counted, and the timing of
// every refresh kept for the trial's record. No clock and no GL here: the caller gives the times.
#pragma once

#include <span>
#include <string>
#include <vector>

namespace ballistic::display {

// Refreshes per content frame at these rates (Hz): the nearest whole number, at least 1.
int refreshes_per_frame(double refresh_rate, double content_rate);

// Why content at `content_rate` Hz cannot be shown as it should on a display refreshing at
// `refresh_rate` Hz (one line), or empty when the content rate is the refresh rate over a whole
// number, within 1 %.
std::string rate_problem(double content_rate, double refresh_rate);

// The refresh rate (Hz) shown by refresh times `times` (s, increasing): one over the median of
// their intervals; 0 with fewer than two times.
double measured_refresh_rate(std::span<const double> times);

// How a stimulus' refreshes went, s and Hz.
struct FrameTiming {
  std::vector<double> refresh_times;  // s, each refresh's time from the first
  double mean_interval = 0, sd_interval = 0;  // of the intervals between refreshes
  int longer_than_1_5 = 0;  // intervals longer than 1.5 refresh intervals (each a refresh missed)
  int longer_than_1_2 = 0;  // ... longer than 1.2 (PsychoPy's rule)
  int late_frames = 0;      // content frames shown later than their slot
  double refresh_rate = 0;  // Hz, the rate it was paced by
};

class RefreshPacer {
 public:
  // `frames` content frames at `content_rate` Hz on a display refreshing at `refresh_rate` Hz.
  RefreshPacer(int frames, double content_rate, double refresh_rate);
  // At a refresh at time t (s; increasing from call to call): the content frame to draw for it,
  // or -1 to show the one shown before. Once done(), returns -1.
  int at_refresh(double t);
  // True once the last content frame has been held for its refreshes.
  bool done() const { return done_; }
  // The refreshes so far.
  FrameTiming timing() const;

 private:
  int frames_, hold_;
  double interval_;        // s, one refresh
  double origin_ = 0;      // s, the refresh grid's origin (moved on by late frames)
  int next_frame_ = 0, next_slot_ = 0;  // the content frame due next, and its refresh on the grid
  bool done_ = false;
  int late_ = 0;
  std::vector<double> times_;
};

}  // namespace ballistic::display
