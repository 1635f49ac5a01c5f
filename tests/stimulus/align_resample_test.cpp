#include <algorithm>
#include <cmath>
#include <vector>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include "ballistic/stimulus/align.h"
#include "ballistic/stimulus/bvh.h"
#include "ballistic/stimulus/kinematics.h"
#include "ballistic/stimulus/resample.h"
#include "ballistic/stimulus/source_jump.h"
#include "ballistic/stimulus/sphere.h"
#include "ballistic/stimulus/synthetic.h"
#include "support.h"

using namespace ballistic::stimulus;
using namespace ballistic::testing;

TEST(Euler, DecompositionInvertsCompositionForEveryOrder) {
  const Channel orders[][3] = {
      {Channel::Zrotation, Channel::Yrotation, Channel::Xrotation}, {Channel::Xrotation, Channel::Yrotation, Channel::Zrotation},
      {Channel::Yrotation, Channel::Xrotation, Channel::Zrotation}, {Channel::Zrotation, Channel::Xrotation, Channel::Yrotation},
      {Channel::Xrotation, Channel::Zrotation, Channel::Yrotation}, {Channel::Yrotation, Channel::Zrotation, Channel::Xrotation}};
  for (const auto& order : orders) {
    const glm::dvec3 angles(35.0, -20.0, 110.0);
    glm::dmat3 r(1.0);
    for (int a = 0; a < 3; ++a) r = r * axis_rotation(channel_axis(order[a]), angles[a]);
    const glm::dvec3 back = euler_degrees(r, order);
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(back[a], angles[a], 1e-9);
  }
}

// Alignment moves every joint rigidly: the aligned pose is the source pose turned and shifted.
void check_alignment(const Motion& m) {
  const SourceJump s = prepare_source(m);
  const Alignment al = alignment_for(m, s.ground, s.com_fit.direction());
  const Motion aligned = align(m, al);
  const auto before = joint_positions(m);
  const auto after = joint_positions(aligned);
  for (std::size_t i = 0; i < before.size(); ++i) ASSERT_NEAR(glm::length(after[i] - al.apply(before[i])), 0.0, 1e-9) << i;
  const auto c = aligned.skeleton.root_position_columns();
  EXPECT_NEAR(aligned.frame(0)[c[0]], 0.0, 1e-9);
  EXPECT_NEAR(aligned.frame(0)[c[2]], 0.0, 1e-9);
  // Ground at y = 0 and the jump along +X.
  const SourceJump a = prepare_source(aligned);
  EXPECT_NEAR(a.ground, 0.0, 1e-9);
  EXPECT_NEAR(a.com_fit.direction().x, 1.0, 1e-9);
}

TEST(Align, BuiltinJump) { check_alignment(builtin_jump(3)); }

// The CMU clips jump in several directions; each is turned onto +X. A built-in jump turned
// by a quarter, a half and minus a quarter turn comes back onto +X too.
TEST(Align, CmuClipsTowardsBothDirections) {
  BALLISTIC_REQUIRE_SHARED();
  const auto clips = cmu_clips();
  ASSERT_GE(clips.size(), 7u) << "the shared CMU clips are missing";
  std::vector<glm::dvec3> directions;
  for (const auto& clip : clips) {
    const Motion m = read_bvh(clip);
    directions.push_back(prepare_source(m).com_fit.direction());
    check_alignment(m);
  }
  double widest = 0;  // the largest angle between two clips' jump directions, degrees
  for (const auto& a : directions)
    for (const auto& b : directions) widest = std::max(widest, std::acos(std::clamp(glm::dot(a, b), -1.0, 1.0)) * 180 / M_PI);
  EXPECT_GT(widest, 90.0) << "the clips do not jump in opposite directions";
  const glm::dvec3 original = prepare_source(builtin_jump(3)).com_fit.direction();
  for (double yaw : {90.0, 180.0, -90.0}) {
    Alignment turn;
    turn.yaw_degrees = yaw;
    const Motion turned = align(builtin_jump(3), turn);
    const glm::dvec3 d = prepare_source(turned).com_fit.direction();
    EXPECT_NEAR(glm::dot(d, original), std::cos(yaw * M_PI / 180), 1e-6) << "yaw " << yaw << ": the jump was not turned";
    check_alignment(turned);
  }
}

TEST(Resample, From120To30HzKeepsEveryFourthFrame) {
  const Motion m = builtin_jump(1);
  const Motion r = resample(m, 30.0);
  EXPECT_NEAR(r.frame_time, 1.0 / 30, 1e-15);
  EXPECT_EQ(r.frames, (m.frames - 1) / 4 + 1);
  for (int f = 0; f < r.frames; ++f)
    for (int c = 0; c < m.skeleton.channel_count; ++c) ASSERT_DOUBLE_EQ(r.frame(f)[c], m.frame(4 * f)[c]);
}

TEST(Resample, NonIntegerRatioInterpolates) {
  const Motion m = builtin_jump(1);
  const Motion r = resample(m, 50.0);  // 2.4 source frames per output frame
  EXPECT_NEAR(r.frame(5)[1], m.frame(12)[1], 1e-12);  // 5 * 2.4 = 12
  EXPECT_NEAR(r.frame(1)[1], 0.6 * m.frame(2)[1] + 0.4 * m.frame(3)[1], 1e-12);
  EXPECT_THROW(resample(m, 0.0), std::invalid_argument);
  EXPECT_THROW(resample(m, -30.0), std::invalid_argument);
}

// Issue 12, item 7: a ball that reads as physical. In flight it is the centre of mass exactly;
// before, it rests on the floor and is launched along the flight's parabola; after, it falls on
// to the floor and rolls to rest. Same frames as the motion, and valid BVH.
TEST(Sphere, FliesOnTheCentreOfMassAndRestsOnTheFloorOutsideTheFlight) {
  const Motion m = builtin_jump(2);
  const SphereOptions options;
  const Motion s = sphere_motion(m, options);
  const auto com = centre_of_mass_path(m);
  const FlightDetection d = detect_flights(m);
  const int T = d.main().start_frame, L = d.main().end_frame;
  const double dt = m.frame_time, rest = d.ground + options.radius;
  const double g = fit_ballistic(com, T, L, dt).gravity;
  ASSERT_EQ(s.frames, m.frames);
  const auto at = [&](int f) { return glm::dvec3(s.frame(f)[0], s.frame(f)[1], s.frame(f)[2]); };
  for (int f = T; f <= L; ++f) ASSERT_NEAR(glm::length(at(f) - com[f]), 0.0, 1e-12) << "frame " << f;
  // Before: at rest on the floor, then launched: a parabola under the flight's gravity, its
  // velocity running on into the flight's.
  int launch = T;
  while (launch > 0 && at(launch - 1).y > rest + 1e-9) --launch;
  ASSERT_GT(launch, 5);
  ASSERT_LT(launch, T - 5);
  for (int f = 0; f < launch; ++f) ASSERT_NEAR(glm::length(at(f) - at(0)), 0.0, 1e-12) << "frame " << f;
  EXPECT_NEAR(at(0).y, rest, 1e-12);
  for (int f = launch + 1; f < T; ++f) ASSERT_NEAR((at(f + 1).y - 2 * at(f).y + at(f - 1).y) / (dt * dt), g, 1e-6) << "frame " << f;
  const double v_in = (at(T).y - at(T - 1).y) / dt, v_out = (com[T + 1].y - com[T].y) / dt;
  EXPECT_NEAR(v_in, v_out, std::abs(g) * dt * 1.5);  // one step of gravity apart, no kink
  // After: down to the floor, then rolling ever slower on it.
  int contact = L;
  while (contact + 1 < s.frames && at(contact + 1).y > rest + 1e-9) ++contact;
  ASSERT_LT(contact + 10, s.frames);
  double last_speed = 1e9;
  for (int f = contact + 1; f + 1 < s.frames; ++f) {
    ASSERT_NEAR(at(f).y, rest, 1e-12);
    const double speed = glm::length(at(f + 1) - at(f)) / dt;
    ASSERT_LE(speed, last_speed + 1e-9) << "frame " << f;
    last_speed = speed;
  }
  EXPECT_GT(at(s.frames - 1).x - at(L).x, 0.0);  // it went on forward
  const Motion again = parse_bvh(format_bvh(s), "sphere");
  EXPECT_EQ(again.skeleton.joints.size(), 1u);
  EXPECT_NEAR(again.frame(10)[1], s.frame(10)[1], 1e-9);
}
