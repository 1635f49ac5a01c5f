// The Done-when list of the stimulus generator, on every CMU clip and every built-in jump.
#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include "ballistic/stimulus/bvh.h"
#include "ballistic/stimulus/centre_of_mass.h"
#include "ballistic/stimulus/flight.h"
#include "ballistic/stimulus/kinematics.h"
#include "ballistic/stimulus/perturb.h"
#include "ballistic/stimulus/synthetic.h"
#include "support.h"

using namespace ballistic::stimulus;
using namespace ballistic::testing;

namespace {

struct Source { std::string name; SourceJump jump; };

const std::vector<Source>& sources() {
  static const std::vector<Source> all = [] {
    std::vector<Source> v;
    for (const auto& clip : cmu_clips()) v.push_back({clip.filename().string(), prepare_source(read_bvh(clip))});
    for (int i = 1; i <= 7; ++i) v.push_back({"builtin" + std::to_string(i), prepare_source(builtin_jump(i))});
    return v;
  }();
  return all;
}

std::vector<glm::dvec3> root_path(const Motion& m) {
  const auto c = m.skeleton.root_position_columns();
  std::vector<glm::dvec3> p(m.frames);
  for (int f = 0; f < m.frames; ++f) p[f] = {m.frame(f)[c[0]], m.frame(f)[c[1]], m.frame(f)[c[2]]};
  return p;
}
glm::dvec3 velocity(const std::vector<glm::dvec3>& p, int f, double dt) { return (p[f + 1] - p[f - 1]) / (2 * dt); }

// Effective gravity as the least-squares fit over frames [from, to] (the robust form of eq. 2
// on noisy capture data).
double fitted_gravity(const std::vector<glm::dvec3>& p, int from, int to, double dt) {
  return fit_ballistic(p, from, to, dt).gravity;
}

// Largest second difference (m per frame^2) of (out - src) root paths over frames [a, b].
double max_jerk_of_difference(const std::vector<glm::dvec3>& out, const std::vector<glm::dvec3>& src, int a, int b) {
  double worst = 0;
  for (int f = a + 1; f < b; ++f) {
    const glm::dvec3 d2 = (out[f + 1] - src[f + 1]) - 2.0 * (out[f] - src[f]) + (out[f - 1] - src[f - 1]);
    worst = std::max(worst, glm::length(d2));
  }
  return worst;
}

class Stimulus : public ::testing::TestWithParam<std::size_t> {
 protected:
  void SetUp() override {
    if (GetParam() >= sources().size()) {
      BALLISTIC_REQUIRE_SHARED();
      GTEST_SKIP() << "no such clip";
    }
  }
  const Source& source() const { return sources()[GetParam()]; }
};

}  // namespace

TEST_P(Stimulus, ZeroErrorChangesNothing) {
  const SourceJump& s = source().jump;
  for (const ErrorSpec spec : {ErrorSpec::none(), ErrorSpec::horizontal_error(0.0), ErrorSpec::vertical_error(0.0),
                               ErrorSpec::composite_error(0.0, 0.0), ErrorSpec::gravity_error(s.com_fit.gravity)}) {
    const Motion out = apply_error(s, spec);
    ASSERT_EQ(out.frames, s.motion.frames) << variety_name(spec.variety);
    double worst = 0;
    for (std::size_t i = 0; i < out.values.size(); ++i) worst = std::max(worst, std::abs(out.values[i] - s.motion.values[i]));
    EXPECT_LE(worst, 1e-9) << variety_name(spec.variety);
  }
}

TEST_P(Stimulus, HorizontalErrorRampsInAndOut) {
  const SourceJump& s = source().jump;
  const double dt = s.motion.frame_time;
  const int T = s.flight.start_frame, L = s.flight.end_frame;
  const auto src = root_path(s.motion);
  const glm::dvec3 dir = s.com_fit.direction();
  for (double e : {-0.5, -0.2, -0.05, 0.05, 0.2, 0.5}) {
    SCOPED_TRACE("E = " + std::to_string(e));
    const Motion out_m = apply_error(s, ErrorSpec::horizontal_error(e));
    ASSERT_EQ(out_m.frames, s.motion.frames);
    const auto out = root_path(out_m);
    const auto dv = [&](int f) { return glm::dot(velocity(out, f, dt) - velocity(src, f, dt), dir); };
    EXPECT_NEAR(dv(T + 12), 0.0, 0.02 * std::abs(e));
    EXPECT_NEAR(dv(T + 24), e, 0.02 * std::abs(e));
    EXPECT_NEAR(dv(L), 0.0, 0.02 * std::abs(e));
    // Frames before takeoff are identical.
    for (int f = 0; f < T * s.motion.skeleton.channel_count; ++f) ASSERT_EQ(out_m.values[f], s.motion.values[f]);
    // No velocity discontinuity: the added path is smooth (a jump in velocity would give a
    // second difference of E dt; a smoothstep ramp over n frames gives at most 1.5 E dt / n).
    EXPECT_LT(max_jerk_of_difference(out, src, 1, out_m.frames - 2), 0.2 * std::abs(e) * dt);
    // Only the root's translation changes.
    for (int f = 0; f < out_m.frames; ++f)
      for (int c = 3; c < s.motion.skeleton.channel_count; ++c) ASSERT_EQ(out_m.frame(f)[c], s.motion.frame(f)[c]);
  }
}

TEST_P(Stimulus, VerticalErrorAddsVelocityAndLandsAtTheSourceHeight) {
  const SourceJump& s = source().jump;
  const double dt = s.motion.frame_time;
  const int T = s.flight.start_frame, L = s.flight.end_frame;
  const auto src_com = centre_of_mass_path(s.motion);
  const auto src_root = root_path(s.motion);
  const auto src_low = lowest_joint_heights(s.motion);
  const double g_src = fitted_gravity(src_com, T, L - 1, dt);
  const auto backward = [&](const std::vector<glm::dvec3>& p, int f) { return (p[f].y - p[f - 1].y) / dt; };
  const auto lowest_after = [](const std::vector<glm::dvec3>& p, int from) {
    double y = 1e9;
    for (std::size_t f = from; f < p.size(); ++f) y = std::min(y, p[f].y);
    return y;
  };
  for (double e : {-0.3, -0.1, 0.1, 0.3}) {
    SCOPED_TRACE("E = " + std::to_string(e));
    Motion out_m;
    StimulusWorkspace ws;
    const StimulusSummary sum = apply_error(s, ErrorSpec::vertical_error(e), out_m, ws);
    const int L2 = sum.flight.end_frame;
    const auto com = centre_of_mass_path(out_m);
    const auto root = root_path(out_m);
    // The vertical velocity change from 0.1 s to 0.2 s after takeoff exceeds the source's by E.
    const double change = backward(root, T + 24) - backward(root, T + 12);
    const double src_change = backward(src_root, T + 24) - backward(src_root, T + 12);
    EXPECT_NEAR(change - src_change, e, 0.02 * std::abs(e));
    // Frames before takeoff are identical.
    for (int f = 0; f < T * s.motion.skeleton.channel_count; ++f) ASSERT_EQ(out_m.values[f], s.motion.values[f]);
    // It lands at the source's landing height: the same landing crouch, on the same floor.
    EXPECT_NEAR(lowest_after(root, L2), lowest_after(src_root, L), 0.01);
    EXPECT_NEAR(lowest_joint_heights(out_m).back(), src_low.back(), 0.01);
    // With continuous velocity: no second difference beyond the source's own plus the ramp's.
    const auto jerk = [](const std::vector<glm::dvec3>& p, int a, int b) {
      double worst = 0;
      for (int f = a + 1; f < b; ++f) worst = std::max(worst, std::abs(p[f + 1].y - 2 * p[f].y + p[f - 1].y));
      return worst;
    };
    EXPECT_LT(jerk(root, T - 3, L2 + 3), 1.25 * jerk(src_root, T - 3, L + 3) + 0.15 * std::abs(e) * dt);
    // Gravity is unchanged: with the added velocity's known displacement E R(t) taken out (R is
    // the integral of the paper's smoothstep ramp from 0.1 s to 0.2 s), the flight is ballistic
    // under the source's gravity.
    std::vector<glm::dvec3> without_error = com;
    for (int f = T; f < L2; ++f) {
      const double t = (f - T) * dt, x = std::clamp((t - 0.1) / 0.1, 0.0, 1.0);
      without_error[f].y -= e * (t < 0.2 ? 0.1 * (x * x * x - 0.5 * x * x * x * x) : 0.05 + (t - 0.2));
    }
    EXPECT_NEAR(fitted_gravity(without_error, T, L2 - 1, dt), g_src, 0.02 * std::abs(g_src));
    // The flight the detector finds lasts what Duration predicts, solved here independently.
    const double vi = s.com_fit.vertical_velocity, g = s.com_fit.gravity, dy = s.com_fit.rise;
    const double t_pred = ((vi + e) + std::sqrt((vi + e) * (vi + e) + 2 * g * (0.15 * e + dy))) / -g;
    FlightOptions on_the_source_floor;
    on_the_source_floor.ground = s.ground;
    const FlightPhase found = detect_flights(out_m, on_the_source_floor).main();
    EXPECT_EQ(found.start_frame, T);
    EXPECT_NEAR(found.duration(dt), t_pred, dt * 1.0001);
    // Pure physics: positive E lengthens the flight, negative shortens it.
    EXPECT_EQ(L2 > L, e > 0);
  }
}

TEST_P(Stimulus, GravityErrorSetsEffectiveGravity) {
  const SourceJump& s = source().jump;
  const double dt = s.motion.frame_time;
  const int T = s.flight.start_frame, L = s.flight.end_frame;
  const auto src_com = centre_of_mass_path(s.motion);
  const glm::dvec3 src_v0 = velocity(src_com, T, dt);
  const double src_mean_h = glm::length(glm::dvec2(src_com[L].x - src_com[T].x, src_com[L].z - src_com[T].z)) / ((L - T) * dt);
  for (double g : {-7.0, -9.0, -11.0, -13.0}) {
    SCOPED_TRACE("G' = " + std::to_string(g));
    Motion out_m;
    StimulusWorkspace ws;
    const StimulusSummary sum = apply_error(s, ErrorSpec::gravity_error(g), out_m, ws);
    const int L2 = sum.flight.end_frame;
    const auto com = centre_of_mass_path(out_m);
    EXPECT_NEAR(fitted_gravity(com, T, L2, dt), g, 0.03 * std::abs(g));
    EXPECT_NEAR(velocity(com, T, dt).y, src_v0.y, 0.02 * std::abs(src_v0.y));
    const double mean_h = glm::length(glm::dvec2(com[L2].x - com[T].x, com[L2].z - com[T].z)) / ((L2 - T) * dt);
    EXPECT_NEAR(mean_h, src_mean_h, 0.02 * src_mean_h);
    const double vi = s.com_fit.vertical_velocity, dy = s.com_fit.rise;
    const double t_pred = (vi + std::sqrt(vi * vi + 2 * g * dy)) / -g;
    FlightOptions on_the_source_floor;
    on_the_source_floor.ground = s.ground;
    const FlightPhase found = detect_flights(out_m, on_the_source_floor).main();
    EXPECT_EQ(found.start_frame, T);
    EXPECT_NEAR(found.duration(dt), t_pred, dt * 1.0001);
    // Joint rotations stay continuous at takeoff and landing: around each seam no channel's
    // second difference exceeds one and a half times the source's largest there plus half a
    // degree (a step in angular velocity would add the whole velocity, several degrees).
    for (const Joint& j : s.motion.skeleton.joints)
      for (std::size_t k = 0; k < j.channels.size(); ++k) {
        if (!is_rotation(j.channels[k])) continue;
        const int c = j.first_channel + static_cast<int>(k);
        const auto jerk = [&](const Motion& m, int from, int to) {
          double worst = 0;
          for (int f = from; f <= to; ++f)
            worst = std::max(worst, std::abs(std::remainder(m.frame(f + 1)[c] - 2 * m.frame(f)[c] + m.frame(f - 1)[c], 360.0)));
          return worst;
        };
        EXPECT_LE(jerk(out_m, T - 1, T + 2), 1.5 * jerk(s.motion, T - 2, T + 3) + 0.5) << j.name << " at takeoff";
        EXPECT_LE(jerk(out_m, L2 - 2, L2 + 1), 1.5 * jerk(s.motion, L - 3, L + 2) + 0.5) << j.name << " at landing";
      }
    // Higher gravity gives a shorter jump, lower gravity a longer one (appendix).
    EXPECT_EQ(L2 < L, g < s.com_fit.gravity);
  }
}

TEST_P(Stimulus, CompositeCombinesBoth) {
  const SourceJump& s = source().jump;
  const double dt = s.motion.frame_time;
  const int T = s.flight.start_frame;
  const Motion v = apply_error(s, ErrorSpec::vertical_error(0.2));
  const Motion c = apply_error(s, ErrorSpec::composite_error(0.2, 0.2));
  ASSERT_EQ(v.frames, c.frames);
  const auto pv = root_path(v), pc = root_path(c);
  const glm::dvec3 dir = s.com_fit.direction();
  EXPECT_NEAR(glm::dot(velocity(pc, T + 24, dt) - velocity(pv, T + 24, dt), dir), 0.2, 0.004);
  EXPECT_NEAR(velocity(pc, T + 24, dt).y, velocity(pv, T + 24, dt).y, 1e-9);
}

TEST_P(Stimulus, WorkspaceIsReusedWithoutGrowing) {
  const SourceJump& s = source().jump;
  Motion out;
  StimulusWorkspace ws;
  apply_error(s, ErrorSpec::gravity_error(-7.0), out, ws);  // the longest output
  const auto* values = out.values.data();
  const auto* root = ws.root.data();
  for (const ErrorSpec spec : {ErrorSpec::horizontal_error(0.3), ErrorSpec::vertical_error(-0.3),
                               ErrorSpec::gravity_error(-12.0), ErrorSpec::composite_error(0.1, 0.1)}) {
    apply_error(s, spec, out, ws);
    EXPECT_EQ(out.values.data(), values) << variety_name(spec.variety);
    EXPECT_EQ(ws.root.data(), root) << variety_name(spec.variety);
  }
}

INSTANTIATE_TEST_SUITE_P(Sources, Stimulus, ::testing::Range<std::size_t>(0, 14),
                         [](const auto& info) { return "source" + std::to_string(info.param); });

TEST(StimulusSpec, BadSpecsAreRefusedByField) {
  const SourceJump s = prepare_source(builtin_jump(1));
  const auto message = [&](ErrorSpec spec) {
    try { apply_error(s, spec); } catch (const std::invalid_argument& e) { return std::string(e.what()); }
    return std::string();
  };
  EXPECT_NE(message(ErrorSpec::horizontal_error(9.0)).find("horizontal error"), std::string::npos);
  EXPECT_NE(message(ErrorSpec::vertical_error(NAN)).find("vertical error"), std::string::npos);
  EXPECT_NE(message(ErrorSpec::gravity_error(9.8)).find("gravity"), std::string::npos);
  EXPECT_THROW(apply_error(s, ErrorSpec::vertical_error(-1.9)), std::domain_error);  // never gets off the ground
  EXPECT_THROW(parse_variety("sideways"), std::invalid_argument);
}
