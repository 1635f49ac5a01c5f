// Frame pacing on refresh times a browser gives (display/pacing.h): no GL and no clock, so every
// expectation is counted by hand from the refresh grid.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "ballistic/display/pacing.h"

namespace {

using ballistic::display::RefreshPacer;

// What each refresh of `times` shows: the content frame drawn, or -1.
std::vector<int> shown(RefreshPacer& pacer, const std::vector<double>& times) {
  std::vector<int> out;
  for (double t : times) out.push_back(pacer.at_refresh(t));
  return out;
}

std::vector<double> refreshes(int from, int to, double rate, double offset = 0) {
  std::vector<double> t;
  for (int k = from; k < to; ++k) t.push_back(offset + k / rate);
  return t;
}

}  // namespace

// 30 Hz content on a 60 Hz display: each frame held for two refreshes, the last one's hold
// ending the stimulus; even intervals, none long.
TEST(Pacing, EachContentFrameIsHeldForItsRefreshes) {
  RefreshPacer pacer(4, 30.0, 60.0);
  const std::vector<int> s = shown(pacer, refreshes(0, 9, 60.0, 12.5));
  EXPECT_EQ(s, (std::vector<int>{0, -1, 1, -1, 2, -1, 3, -1, -1}));
  EXPECT_TRUE(pacer.done());
  const auto t = pacer.timing();
  EXPECT_EQ(t.refresh_times.size(), 9u);
  EXPECT_NEAR(t.mean_interval, 1.0 / 60.0, 1e-12);
  EXPECT_NEAR(t.sd_interval, 0.0, 1e-9);
  EXPECT_EQ(t.longer_than_1_5, 0);
  EXPECT_EQ(t.late_frames, 0);
  EXPECT_NEAR(t.refresh_times.back(), 8 / 60.0, 1e-12);  // from the first refresh
}

// 100 ms with no refresh (the page's main loop stalled): the frame due meanwhile is shown late,
// not skipped, and counted; the frames after it keep their holds from there.
TEST(Pacing, AStallShowsTheDueFrameLateAndCountsIt) {
  RefreshPacer pacer(6, 30.0, 60.0);
  std::vector<double> times = refreshes(0, 3, 60.0);      // frames 0 and 1 on time
  for (double t : refreshes(9, 14, 60.0)) times.push_back(t);  // refreshes 3 to 8 missing
  const std::vector<int> s = shown(pacer, times);
  // Refresh 9 shows frame 2 (due at refresh 4): late. Then 3 at 11, 4 at 13.
  EXPECT_EQ(s, (std::vector<int>{0, -1, 1, 2, -1, 3, -1, 4}));
  const auto t = pacer.timing();
  EXPECT_EQ(t.late_frames, 1);
  EXPECT_EQ(t.longer_than_1_5, 1);
  EXPECT_EQ(t.longer_than_1_2, 1);
  EXPECT_NEAR(t.refresh_times[3] - t.refresh_times[2], 7 / 60.0, 1e-12);
  EXPECT_FALSE(pacer.done());
}

// PsychoPy's rule counts an interval 1.3 refreshes long; a missed refresh needs 1.5.
TEST(Pacing, LongIntervalsAreCountedAgainstBothRules) {
  RefreshPacer pacer(100, 60.0, 60.0);
  shown(pacer, {0.0, 1.3 / 60, 2.3 / 60, 4.0 / 60});
  const auto t = pacer.timing();
  EXPECT_EQ(t.longer_than_1_2, 2);  // 1.3 and 1.7 refreshes
  EXPECT_EQ(t.longer_than_1_5, 1);  // 1.7
}

TEST(Pacing, ContentRatesAreCheckedAgainstTheRefresh) {
  EXPECT_EQ(ballistic::display::rate_problem(30.0, 60.0), "");
  EXPECT_EQ(ballistic::display::rate_problem(30.0, 119.88), "");  // 29.97 Hz: within 1 %
  EXPECT_NE(ballistic::display::rate_problem(30.0, 144.0).find("28.8 Hz"), std::string::npos);
  EXPECT_NE(ballistic::display::rate_problem(30.0, 75.0), "");
  EXPECT_EQ(ballistic::display::refreshes_per_frame(144.0, 30.0), 5);
  // The median interval: one late refresh does not move the measured rate.
  EXPECT_NEAR(ballistic::display::measured_refresh_rate(std::vector<double>{0, 1 / 144.0, 2 / 144.0, 5 / 144.0, 6 / 144.0}), 144.0, 1e-9);
  EXPECT_EQ(ballistic::display::measured_refresh_rate(std::vector<double>{1.0}), 0.0);
}
