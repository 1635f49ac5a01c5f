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
    ErrorSpec spec = ErrorSpec::vertical_error(e);
    spec.deseam = Deseam::AfterLanding;  // the flight stays ballistic: its gravity is measurable
    const StimulusSummary sum = apply_error(s, spec, out_m, ws);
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
    ErrorSpec spec = ErrorSpec::gravity_error(g);
    spec.deseam = Deseam::AfterLanding;  // the flight stays ballistic: its gravity is measurable
    const StimulusSummary sum = apply_error(s, spec, out_m, ws);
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

namespace {

// One error of the Done-when list, with what physics says it must do to the source's flight.
struct Case {
  ErrorSpec spec;
  std::string name;
};

std::vector<Case> every_variety(Deseam where) {
  std::vector<Case> cases = {{ErrorSpec::horizontal_error(0.3), "horizontal +0.3"},
                             {ErrorSpec::horizontal_error(-0.3), "horizontal -0.3"},
                             {ErrorSpec::vertical_error(0.3), "vertical +0.3"},
                             {ErrorSpec::vertical_error(-0.3), "vertical -0.3"},
                             {ErrorSpec::gravity_error(-7.0), "gravity decreased -7"},
                             {ErrorSpec::gravity_error(-13.0), "gravity increased -13"},
                             {ErrorSpec::composite_error(0.3, -0.2), "composite +0.3, -0.2"}};
  for (Case& c : cases) {
    c.spec.deseam = where;
    c.name += where == Deseam::Paper ? " (paper)" : " (after-landing)";
  }
  return cases;
}

// The shown flight's landing seam, by kinematics: Duration's flight time solved here, rounded to
// whole frames t_w; the height the un-seamed flight reaches there relative to the source's
// landing (dy, m) and its vertical velocity relative to the source's (dv, m/s).
struct Seam { int frames = 0; double t_w = 0, dy = 0, dv = 0; };
Seam expected_seam(const SourceJump& s, const ErrorSpec& spec) {
  const double dt = s.motion.frame_time;
  const double vi = s.com_fit.vertical_velocity, rise = s.com_fit.rise;
  const double t_m = (s.flight.end_frame - s.flight.start_frame) * dt;
  const double e = spec.variety == ErrorVariety::Vertical || spec.variety == ErrorVariety::Composite ? spec.vertical : 0.0;
  const double g = spec.variety == ErrorVariety::Gravity ? spec.gravity : s.com_fit.gravity;
  const double t_n = ((vi + e) + std::sqrt((vi + e) * (vi + e) + 2 * g * (0.15 * e + rise))) / -g;
  Seam seam;
  seam.frames = static_cast<int>(std::lround(t_n / dt));
  seam.t_w = seam.frames * dt;
  seam.dy = vi * seam.t_w + 0.5 * g * seam.t_w * seam.t_w + e * (seam.t_w - 0.15) - rise;
  seam.dv = (g * seam.t_w + e) - s.com_fit.gravity * t_m;
  return seam;
}

// The appendix's Deseam cubic that takes the flight back to the source's landing height and
// velocity (dY = -dy, dV = -dv) over the paper's window, at t seconds after takeoff.
double paper_cubic(const Seam& seam, bool vertical_error, double t) {
  const double t_a = vertical_error || seam.t_w >= 0.4 ? 0.2 : 0.5 * seam.t_w, w = seam.t_w - t_a;
  if (t < t_a - 1e-9) return 0.0;
  const double u = (t - t_a) / w, dY = -seam.dy, dV = -seam.dv;
  return (-2 * dY + w * dV) * u * u * u + (3 * dY - w * dV) * u * u;
}

// Largest |second difference| of the cubic that closes a seam (dy, dv) over w seconds, per dt^2.
double seam_curvature(double dy, double dv, double w) { return (6 * std::abs(dy) + 4 * w * std::abs(dv)) / (w * w); }

}  // namespace

// Done 1 of "stimuli as the paper made them": for every variety and both seam placements, the
// motion up to takeoff is untouched, the error is the one asked for, and from the landing frame
// on the source's own frames follow, at the source's height and with its joint angles.
TEST_P(Stimulus, EveryErrorLandsWhereTheSourceLands) {
  const SourceJump& s = source().jump;
  const double dt = s.motion.frame_time;
  const int T = s.flight.start_frame, L = s.flight.end_frame;
  const int channels = s.motion.skeleton.channel_count;
  const auto src = root_path(s.motion);
  const auto src_com = centre_of_mass_path(s.motion);
  const glm::dvec3 dir = s.com_fit.direction();
  const auto d2y = [](const std::vector<glm::dvec3>& p, int f) { return p[f + 1].y - 2 * p[f].y + p[f - 1].y; };
  double worst_landing = 0;  // m, over every variety and placement
  for (const Deseam where : {Deseam::Paper, Deseam::AfterLanding})
    for (const Case& c : every_variety(where)) {
      SCOPED_TRACE(c.name);
      Motion out_m;
      StimulusWorkspace ws;
      const StimulusSummary sum = apply_error(s, c.spec, out_m, ws);
      const bool warped = c.spec.variety != ErrorVariety::Horizontal;
      const Seam seam = warped ? expected_seam(s, c.spec) : Seam{L - T, (L - T) * dt, 0, 0};
      const int L2 = T + seam.frames, shift = L2 - L;
      ASSERT_EQ(sum.flight.end_frame, L2);
      ASSERT_EQ(out_m.frames, s.motion.frames + shift);
      const auto out = root_path(out_m);
      const auto com = centre_of_mass_path(out_m);

      // Takeoff and the frames before it are untouched.
      for (int i = 0; i < (T + 1) * channels; ++i) ASSERT_NEAR(out_m.values[i], s.motion.values[i], 1e-9) << "value " << i;

      // The error asked for: the velocity step over the ramp, or the effective gravity.
      const auto step = [&](const std::vector<glm::dvec3>& p, const glm::dvec3& d) {
        return glm::dot(p[T + 24] - p[T + 23], d) / dt - glm::dot(p[T + 12] - p[T + 11], d) / dt;
      };
      const double h = c.spec.horizontal, v = c.spec.vertical;
      if (c.spec.variety == ErrorVariety::Horizontal || c.spec.variety == ErrorVariety::Composite) {
        EXPECT_NEAR(step(out, dir) - step(src, dir), h, 0.03 * std::abs(h));
      }
      if (c.spec.variety == ErrorVariety::Vertical || c.spec.variety == ErrorVariety::Composite) {
        EXPECT_NEAR(step(out, {0, 1, 0}) - step(src, {0, 1, 0}), v, 0.03 * std::abs(v));
      }
      if (c.spec.variety == ErrorVariety::Gravity) {
        // The effective gravity Timewarp gave the flight: the least-squares fit of the centre of
        // mass over it (the robust form of eq. 2 on capture data), with the paper's landing
        // correction (the appendix cubic, checked on its own below) taken out.
        std::vector<glm::dvec3> flight = com;
        if (where == Deseam::Paper)
          for (int f = T; f <= L2; ++f) flight[f].y -= paper_cubic(seam, false, (f - T) * dt);
        EXPECT_NEAR(fitted_gravity(flight, T, L2, dt), c.spec.gravity, 0.03 * std::abs(c.spec.gravity));
      }

      // From five frames after landing the root is at the source's height, a whole number of
      // frames later; the joint angles from the landing frame on are the source's within a frame.
      for (int f = L2 + 5; f < out_m.frames; ++f) ASSERT_NEAR(out[f].y, src[f - shift].y, 0.01) << "frame " << f;
      for (int f = L2 + 5; f < out_m.frames; ++f) worst_landing = std::max(worst_landing, std::abs(out[f].y - src[f - shift].y));
      for (int f = L2; f < out_m.frames; ++f)
        for (int col = 3; col < channels; ++col) {
          const int g = f - shift;
          const double here = s.motion.frame(g)[col];
          double lo = here, hi = here;
          for (const int n : {g - 1, g + 1})
            if (n >= 0 && n < s.motion.frames) {
              const double near = here + std::remainder(s.motion.frame(n)[col] - here, 360.0);
              lo = std::min(lo, near), hi = std::max(hi, near);
            }
          const double a = here + std::remainder(out_m.frame(f)[col] - here, 360.0);
          ASSERT_TRUE(a >= lo - 1e-6 && a <= hi + 1e-6) << "frame " << f << " channel " << col;
        }

      // No velocity jump beyond what the ramps need. In the flight: the source's own largest
      // second difference (played at the warp's speed), plus the error ramp's (a smoothstep over 0.1 s: 15 E / s^2), the
      // gravity change and the seam cubic's curvature. After landing, frame by frame: the
      // source's, plus the after-landing seam's.
      const double w_paper = seam.t_w - paper_seam_start(c.spec.variety != ErrorVariety::Gravity, seam.t_w);
      double flight_src = 0, flight_out = 0;
      for (int f = T - 2; f < L; ++f) flight_src = std::max(flight_src, std::abs(d2y(src, f)));
      for (int f = T - 2; f < L2; ++f) flight_out = std::max(flight_out, std::abs(d2y(out, f)));
      const double g_change = c.spec.variety == ErrorVariety::Gravity ? std::abs(c.spec.gravity - s.com_fit.gravity) : 0.0;
      const double in_flight = 15 * (std::abs(h) + std::abs(v)) + g_change +
                               (where == Deseam::Paper ? seam_curvature(seam.dy, seam.dv, w_paper) : 0.0);
      // A compressed flight plays the source's own wiggles faster: the ease-in/ease-out map's
      // speed peaks mid-flight at (1.5 - 0.5 k) / k source seconds per second (k = t_w / t_m).
      const double k = c.spec.variety == ErrorVariety::Gravity ? seam.t_w / ((L - T) * dt) : 1.0;
      const double speed = std::max(1.0, (1.5 - 0.5 * k) / k);
      EXPECT_LE(flight_out, 1.25 * speed * speed * flight_src + in_flight * dt * dt);
      const double after = where == Deseam::AfterLanding ? seam_curvature(seam.dy, seam.dv, kLandingSeam) : 0.0;
      for (int f = L2; f + 1 < out_m.frames; ++f)
        ASSERT_LE(std::abs(d2y(out, f) - d2y(src, f - shift)), (after + (f == L2 ? in_flight : 0.0)) * dt * dt + 1e-9)
            << "frame " << f;
    }
  std::printf("%s: root height from 5 frames after landing within %.4f m of the source's\n", source().name.c_str(), worst_landing);
}

// Done 2: the paper's Deseam on a vertical error is the appendix's cubic, computed here from the
// jump's kinematics: the paper-placed motion differs from the un-seamed flight (the after-landing
// placement leaves the flight as Timewarp and AddError made it) by D(t) from 0.2 s to landing.
TEST(StimulusDeseam, PaperPlacementAddsTheAppendixCubicInsideTheFlight) {
  const SourceJump s = prepare_source(builtin_jump(4));
  const double dt = s.motion.frame_time;
  const int T = s.flight.start_frame;
  for (const double e : {0.3, 0.6}) {
    SCOPED_TRACE("E = " + std::to_string(e));
    ErrorSpec paper = ErrorSpec::vertical_error(e), after = paper;
    after.deseam = Deseam::AfterLanding;
    const auto p = root_path(apply_error(s, paper)), a = root_path(apply_error(s, after));
    const Seam seam = expected_seam(s, paper);
    const int L2 = T + seam.frames;
    EXPECT_GT(std::abs(seam.dv), 0.02);  // a real seam to close
    for (int f = 0; f <= L2; ++f) {
      ASSERT_NEAR(p[f].y - a[f].y, paper_cubic(seam, true, (f - T) * dt), 1e-9) << "frame " << f;
      ASSERT_EQ(p[f].x, a[f].x);
      ASSERT_EQ(p[f].z, a[f].z);
    }
    // After landing the paper's motion is the source's, moved only horizontally.
    const auto src = root_path(s.motion);
    const int shift = L2 - s.flight.end_frame;
    for (std::size_t f = L2 + 1; f < p.size(); ++f) ASSERT_NEAR(p[f].y, src[f - shift].y, 1e-9) << "frame " << f;
  }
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

// A lateral error adds E m/s across the jump direction in the ground plane (to the jumper's
// left for E > 0: up x along), ramped in from 0.1 s to 0.2 s after takeoff and out again by
// landing, and nothing along the jump or upwards: the root's velocity step at 0.2 s is E within
// 3 % on every clip.
TEST_P(Stimulus, LateralErrorStepsAcrossTheJump) {
  const SourceJump& s = source().jump;
  const double dt = s.motion.frame_time;
  const int T = s.flight.start_frame, L = s.flight.end_frame;
  const auto src = root_path(s.motion);
  const glm::dvec3 along = s.com_fit.direction();
  const glm::dvec3 left = glm::cross(glm::dvec3(0, 1, 0), along);
  ASSERT_NEAR(glm::length(left), 1.0, 1e-12);
  for (double e : {-0.5, 0.2, 0.5}) {
    SCOPED_TRACE("E = " + std::to_string(e));
    const Motion out_m = apply_error(s, make_error(ErrorVariety::Lateral, e));
    ASSERT_EQ(out_m.frames, s.motion.frames);
    const auto out = root_path(out_m);
    const auto dv = [&](int f) { return velocity(out, f, dt) - velocity(src, f, dt); };
    const int at_ramp_end = T + static_cast<int>(std::lround(kRampEnd / dt));
    EXPECT_NEAR(glm::dot(dv(at_ramp_end), left), e, 0.03 * std::abs(e));
    EXPECT_NEAR(glm::dot(dv(at_ramp_end), along), 0.0, 1e-9);
    EXPECT_NEAR(dv(at_ramp_end).y, 0.0, 1e-9);
    EXPECT_NEAR(glm::dot(dv(T + 12), left), 0.0, 0.03 * std::abs(e));
    EXPECT_NEAR(glm::dot(dv(L), left), 0.0, 0.03 * std::abs(e));
    EXPECT_LT(max_jerk_of_difference(out, src, 1, out_m.frames - 2), 0.2 * std::abs(e) * dt);
  }
}
