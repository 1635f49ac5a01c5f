#include "ballistic/display/pacing.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace ballistic::display {

int refreshes_per_frame(double refresh_rate, double content_rate) {
  return std::max(1, static_cast<int>(std::lround(refresh_rate / content_rate)));
}

std::string rate_problem(double content_rate, double refresh_rate) {
  const double presented = refresh_rate / refreshes_per_frame(refresh_rate, content_rate);
  if (std::abs(presented - content_rate) <= 0.01 * content_rate) return "";
  char why[256];
  std::snprintf(why, sizeof why, "the display refreshes at %.1f Hz, so %.1f Hz content would be shown at %.1f Hz (give a content rate of %.1f / n Hz)",
                refresh_rate, content_rate, presented, refresh_rate);
  return why;
}

double measured_refresh_rate(std::span<const double> times) {
  if (times.size() < 2) return 0;
  std::vector<double> d(times.size() - 1);
  for (std::size_t i = 1; i < times.size(); ++i) d[i - 1] = times[i] - times[i - 1];
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  const double median = d[d.size() / 2];
  return median > 0 ? 1.0 / median : 0;
}

RefreshPacer::RefreshPacer(int frames, double content_rate, double refresh_rate)
    : frames_(std::max(frames, 0)), hold_(refreshes_per_frame(refresh_rate, content_rate)), interval_(1.0 / refresh_rate) {
  times_.reserve(static_cast<std::size_t>(frames_) * hold_ + 64);
  done_ = frames_ == 0;
}

int RefreshPacer::at_refresh(double t) {
  if (done_) return -1;
  times_.push_back(t);  // reserved for the refreshes the content takes at the rate given
  if (next_frame_ == 0 && next_slot_ == 0) origin_ = t;
  // This refresh's place on the grid, and whether the content frame due is due by now.
  const int slot = static_cast<int>(std::lround((t - origin_) / interval_));
  if (slot < next_slot_) return -1;
  if (next_frame_ == frames_) {  // the last frame's hold is over
    done_ = true;
    return -1;
  }
  if (slot > next_slot_) {  // shown late: later frames keep their holds
    ++late_;
    origin_ += (slot - next_slot_) * interval_;
  }
  next_slot_ += hold_;
  return next_frame_++;
}

FrameTiming RefreshPacer::timing() const {
  FrameTiming f;
  f.refresh_rate = 1.0 / interval_;
  f.late_frames = late_;
  if (times_.empty()) return f;
  for (double t : times_) f.refresh_times.push_back(t - times_.front());
  const std::size_t n = times_.size() - 1;
  if (n == 0) return f;
  double sum = 0, sum2 = 0;
  for (std::size_t i = 1; i < times_.size(); ++i) {
    const double d = times_[i] - times_[i - 1];
    sum += d;
    sum2 += d * d;
    f.longer_than_1_5 += d > 1.5 * interval_;
    f.longer_than_1_2 += d > 1.2 * interval_;
  }
  f.mean_interval = sum / n;
  f.sd_interval = n > 1 ? std::sqrt(std::max(0.0, (sum2 - sum * sum / n) / (n - 1))) : 0;
  return f;
}

}  // namespace ballistic::display
