#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "ballistic/stimulus/appendix.h"
#include "ballistic/stimulus/synthetic.h"

using namespace ballistic::stimulus;

TEST(Appendix, RampinRisesSmoothlyFromZeroToE) {
  std::vector<double> u(40);
  rampin(0.5, 12, 24, u);
  EXPECT_DOUBLE_EQ(u[11], 0.0);
  EXPECT_DOUBLE_EQ(u[12], 0.0);
  EXPECT_DOUBLE_EQ(u[18], 0.25);  // s(1/2) = 1/2
  EXPECT_DOUBLE_EQ(u[24], 0.5);
  EXPECT_DOUBLE_EQ(u[39], 0.5);
  for (int i = 13; i <= 24; ++i) EXPECT_GT(u[i], u[i - 1]);
}

TEST(Appendix, GetPositionIntegratesVelocity) {
  const double dt = 1.0 / 120;
  std::vector<double> u(121, 2.0), v(121);
  get_position(u, dt, v);
  EXPECT_NEAR(v[120], 2.0, 1e-12);  // 2 m/s for 1 s
  // A smoothstep ramp from 0 to E over [a, b] moves E (b - a) dt / 2 by its end (the 0.15 E term of
  // Duration: E/20 for the paper's 0.1 s ramp); the trapezoid rule is exact to O(dt^2).
  rampin(1.0, 12, 24, u);
  get_position(u, dt, v);
  EXPECT_NEAR(v[24], 0.05, 1e-4);
  EXPECT_NEAR(v[120], 0.05 + (120 - 24) * dt, 1e-4);
}

TEST(Appendix, DurationIsTheKinematicFlightTime) {
  // No error, takeoff and landing at one height: t = 2 V_i / |G|.
  EXPECT_NEAR(duration(2.0, -9.8, 0.0, 0.0), 4.0 / 9.8, 1e-12);
  // With an error: integrate the flight numerically, ramp included, and find the landing.
  for (double e : {-0.3, -0.1, 0.1, 0.3}) {
    const double vi = 1.4, g = -9.8, dy = -0.03, step = 1e-6;
    double y = 0, v = vi, t = 0;
    while (true) {
      const double ramp = t < 0.1 ? 0.0 : t > 0.2 ? 1.0 : smoothstep((t - 0.1) / 0.1);
      const double vt = v + e * ramp;
      const double y_next = y + vt * step;
      v += g * step;
      t += step;
      if (t > 0.25 && y_next <= dy) break;
      y = y_next;
    }
    EXPECT_NEAR(duration(vi, g, e, dy), t, 1e-4) << "E = " << e;
  }
  EXPECT_THROW(duration(1.0, -9.8, 0.0, 1.0), std::domain_error);  // cannot reach 1 m up
  EXPECT_THROW(duration(1.0, 9.8, 0.0, 0.0), std::domain_error);   // gravity upwards
}

TEST(Appendix, DeseamClosesPositionAndVelocity) {
  // Sampled finely so that finite differences show the continuous cubic's end conditions.
  const double dt = 1e-5, t_a = 0.2, t_b = 0.3;
  std::vector<glm::dvec3> root(30001, glm::dvec3(0.0));
  deseam(0.01, -0.2, t_a, t_b, dt, root);
  const int a = 20000, b = 30000;
  EXPECT_DOUBLE_EQ(root[a].y, 0.0);
  EXPECT_NEAR(root[b].y, 0.01, 1e-12);
  EXPECT_NEAR((root[b].y - root[b - 1].y) / dt, -0.2, 1e-3);
  EXPECT_NEAR((root[a + 1].y - root[a].y) / dt, 0.0, 1e-3);
  EXPECT_EQ(root[a - 1].y, 0.0);
  for (const auto& p : root) { EXPECT_EQ(p.x, 0.0); EXPECT_EQ(p.z, 0.0); }
}

TEST(Appendix, TimewarpToTheSameDurationChangesNothing) {
  const SourceJump s = prepare_source(builtin_jump(2));
  const int m = s.flight.end_frame - s.flight.start_frame;
  Motion out = s.motion;
  timewarp(s.motion, s.flight, s.com_fit, m * s.motion.frame_time, s.com_fit.gravity, out);
  for (std::size_t i = 0; i < out.values.size(); ++i) ASSERT_NEAR(out.values[i], s.motion.values[i], 1e-9) << i;
}
