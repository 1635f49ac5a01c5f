#include <cstdio>
#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include "ballistic/stimulus/bvh.h"
#include "ballistic/stimulus/centre_of_mass.h"
#include "ballistic/stimulus/flight.h"
#include "ballistic/stimulus/kinematics.h"
#include "ballistic/stimulus/source_jump.h"
#include "ballistic/stimulus/synthetic.h"
#include "support.h"

using namespace ballistic::stimulus;

namespace {

// How a motion's root (pelvis) moves inside its flight, less two frames at each end of the
// detected (7 cm) flight: the range of its horizontal speed (m/s) and its mean vertical
// acceleration (m/s^2), from central differences.
struct RootInFlight { double horizontal_speed_range, mean_vertical_acceleration; };
RootInFlight root_in_flight(const Motion& m) {
  const FlightPhase f = detect_flights(m).main();
  const auto c = m.skeleton.root_position_columns();
  const double dt = m.frame_time;
  const auto velocity = [&](int i) {
    const auto a = m.frame(i - 1), b = m.frame(i + 1);
    return glm::dvec3(b[c[0]] - a[c[0]], b[c[1]] - a[c[1]], b[c[2]] - a[c[2]]) / (2 * dt);
  };
  const int first = f.start_frame + 2, last = f.end_frame - 2;
  double lo = 1e9, hi = -1e9;
  for (int i = first; i <= last; ++i) {
    const glm::dvec3 v = velocity(i);
    const double speed = std::hypot(v.x, v.z);
    lo = std::min(lo, speed), hi = std::max(hi, speed);
  }
  return {hi - lo, (velocity(last).y - velocity(first).y) / ((last - first) * dt)};
}

}  // namespace

// Issue 12, item 3: the built-in jumps' root rides the centre of mass as a real pelvis does. The
// seven CMU clips set the yardstick: the built-ins' horizontal speed range within the flight at
// most 1.5 times the CMU clips' largest, and a mean vertical acceleration in [-10.3, -9.3] m/s^2
// (the CMU roots span -9.5 to -10.2).
TEST(Synthetic, RootsMoveThroughTheFlightAsCapturedOnesDo) {
  BALLISTIC_REQUIRE_SHARED();
  const auto clips = ballistic::testing::cmu_clips();
  ASSERT_EQ(clips.size(), 7u);
  double cmu_range = 0;
  for (const auto& clip : clips) {
    const RootInFlight r = root_in_flight(read_bvh(clip));
    cmu_range = std::max(cmu_range, r.horizontal_speed_range);
    EXPECT_GE(r.mean_vertical_acceleration, -10.3) << clip.filename();
    EXPECT_LE(r.mean_vertical_acceleration, -9.3) << clip.filename();
  }
  EXPECT_GT(cmu_range, 0.1);  // capture noise and limb motion: never zero
  std::printf("CMU roots: largest horizontal speed range %.3f m/s\n", cmu_range);
  for (int i = 1; i <= 7; ++i) {
    const RootInFlight r = root_in_flight(builtin_jump(i));
    std::printf("built-in jump %d: horizontal speed range %.3f m/s, mean vertical acceleration %.2f m/s^2\n", i,
                r.horizontal_speed_range, r.mean_vertical_acceleration);
    EXPECT_LE(r.horizontal_speed_range, 1.5 * cmu_range) << "built-in jump " << i;
    EXPECT_GE(r.mean_vertical_acceleration, -10.3) << "built-in jump " << i;
    EXPECT_LE(r.mean_vertical_acceleration, -9.3) << "built-in jump " << i;
  }
}

TEST(Synthetic, SevenVariantsWithThePapersMeanTakeoffVelocity) {
  const auto params = builtin_jump_params();
  ASSERT_EQ(params.size(), 7u);
  double vh = 0, vv = 0;
  for (const auto& p : params) { vh += p.takeoff_horizontal; vv += p.takeoff_vertical; }
  EXPECT_NEAR(vh / 7, 1.5, 0.05);
  EXPECT_NEAR(vv / 7, 2.0, 0.05);
}

class SyntheticJump : public ::testing::TestWithParam<int> {};

TEST_P(SyntheticJump, FlightIsExactlyBallistic) {
  const SyntheticJumpParams p = builtin_jump_params()[GetParam() - 1];
  const Motion m = builtin_jump(GetParam());
  const SyntheticTiming timing = synthetic_timing(p);
  const auto com = centre_of_mass_path(m);
  const double dt = m.frame_time;
  const int first = static_cast<int>(std::ceil(timing.takeoff / dt)), last = static_cast<int>(std::floor(timing.landing / dt));
  // Between toe-off and touch-down the centre of mass is a parabola under g with the takeoff
  // velocity asked for: second differences are g dt^2 and the horizontal speed is constant.
  for (int f = first + 1; f < last; ++f) {
    EXPECT_NEAR((com[f + 1].y - 2 * com[f].y + com[f - 1].y) / (dt * dt), p.gravity, 1e-6);
    EXPECT_NEAR((com[f + 1].z - com[f - 1].z) / (2 * dt), p.takeoff_horizontal, 1e-6);
    EXPECT_NEAR(com[f].x, 0.0, 1e-9);
  }
  const double t1 = (first + 1) * dt - timing.takeoff;
  EXPECT_NEAR((com[first + 2].y - com[first].y) / (2 * dt) - p.gravity * t1, p.takeoff_vertical, 1e-6);
}

TEST_P(SyntheticJump, FeetStayPlantedInStanceAndClearTheGroundInFlight) {
  const SyntheticJumpParams p = builtin_jump_params()[GetParam() - 1];
  const Motion m = builtin_jump(GetParam());
  const SyntheticTiming timing = synthetic_timing(p);
  const auto pos = joint_positions(m);
  const std::size_t n = m.skeleton.joints.size();
  const int toe = m.skeleton.find("LeftToeBase");
  const double dt = m.frame_time;
  const glm::dvec3 start = pos[toe];
  const glm::dvec3 end = pos[(m.frames - 1) * n + toe];
  for (int f = 0; f < m.frames; ++f) {
    const double t = f * dt;
    const glm::dvec3 q = pos[f * n + toe];
    if (t < timing.takeoff) {
      EXPECT_NEAR(glm::length(q - start), 0.0, 1e-9) << "frame " << f;
    }
    if (t > timing.landing) {
      EXPECT_NEAR(glm::length(q - end), 0.0, 1e-9) << "frame " << f;
    }
    double lowest = 1e9;
    for (std::size_t j = 0; j < n; ++j) lowest = std::min(lowest, pos[f * n + j].y);
    EXPECT_GE(lowest, start.y - 1e-6) << "a joint went through the floor at frame " << f;
  }
  // A broad jump: it lands well ahead of where it took off.
  EXPECT_GT(end.z - start.z, 0.4);
}

TEST_P(SyntheticJump, RootMovesContinuously) {
  const Motion m = builtin_jump(GetParam());
  const double dt = m.frame_time;
  // Velocity continuity: no second difference larger than a 15 g acceleration.
  for (int f = 1; f + 1 < m.frames; ++f)
    for (int a = 0; a < 3; ++a)
      EXPECT_LT(std::abs(m.frame(f + 1)[a] - 2 * m.frame(f)[a] + m.frame(f - 1)[a]), 150 * dt * dt) << "frame " << f;
}

TEST_P(SyntheticJump, DetectorFindsTheFlightInsideTheContactTimes) {
  const SyntheticJumpParams p = builtin_jump_params()[GetParam() - 1];
  const Motion m = builtin_jump(GetParam());
  const SyntheticTiming timing = synthetic_timing(p);
  const FlightDetection d = detect_flights(m);
  ASSERT_EQ(d.flights.size(), 1u);
  const double dt = m.frame_time;
  const double start = d.main().start_frame * dt, end = d.main().end_frame * dt;
  EXPECT_GT(start, timing.takeoff);
  EXPECT_LT(start, timing.takeoff + 0.1);
  EXPECT_LT(end, timing.landing);
  EXPECT_GT(end, timing.landing - 0.1);
  EXPECT_NO_THROW(prepare_source(m));
}

INSTANTIATE_TEST_SUITE_P(Builtin, SyntheticJump, ::testing::Range(1, 8));

TEST(Synthetic, BadParametersAreRefused) {
  SyntheticJumpParams p;
  p.takeoff_vertical = 0.2;
  EXPECT_THROW(synthetic_jump(p), std::invalid_argument);
  EXPECT_THROW(builtin_jump(0), std::invalid_argument);
  EXPECT_THROW(builtin_jump(8), std::invalid_argument);
}
