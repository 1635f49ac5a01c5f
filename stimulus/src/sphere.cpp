#include "ballistic/stimulus/sphere.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <glm/geometric.hpp>

#include "ballistic/stimulus/source_jump.h"

namespace ballistic::stimulus {

namespace {

// A parabola through `p0` with velocity `v0` (m/s) under gravity g (m/s^2), tau s from p0.
glm::dvec3 along(const glm::dvec3& p0, const glm::dvec3& v0, double g, double tau) {
  return p0 + v0 * tau + glm::dvec3(0.0, 0.5 * g * tau * tau, 0.0);
}

// Time (s, signed) from p0 at which the parabola's height is `rest`: the earlier root (before
// p0) or the later one (after it).
double reaches(double y0, double vy, double g, double rest, bool later) {
  const double disc = std::max(0.0, vy * vy - 2.0 * g * (y0 - rest));
  return later ? (-vy - std::sqrt(disc)) / g : (-vy + std::sqrt(disc)) / g;
}

// The velocity (m/s) at the first or last frame of com[a..b], from its ballistic fit.
glm::dvec3 end_velocity(std::span<const glm::dvec3> com, int a, int b, double dt, bool at_end) {
  const BallisticFit fit = fit_ballistic(com, a, b, dt);
  const double vy = fit.vertical_velocity + (at_end ? fit.gravity * (b - a) * dt : 0.0);
  return {fit.horizontal_velocity.x, vy, fit.horizontal_velocity.y};
}

}  // namespace

std::vector<glm::dvec3> sphere_path(std::span<const glm::dvec3> com, const FlightPhase& flight, double dt, double ground,
                                    const SphereOptions& o) {
  const int n = static_cast<int>(com.size());
  const int T = flight.start_frame, L = flight.end_frame;
  if (T < 0 || L >= n || L - T < 4) throw std::invalid_argument("sphere path: the flight must lie inside the path");
  if (!(o.radius > 0) || !(o.rolling_decel > 0)) throw std::invalid_argument("sphere path: radius and rolling deceleration must be positive");
  const double g = fit_ballistic(com, T, L, dt).gravity;
  if (!(g < 0)) throw std::invalid_argument("sphere path: the flight is not ballistic");
  const int tenth = std::max(3, std::min(L - T, static_cast<int>(std::lround(0.1 / dt))));
  const glm::dvec3 v_takeoff = end_velocity(com, T, T + tenth, dt, false);
  const glm::dvec3 v_landing = end_velocity(com, L - tenth, L, dt, true);
  const double rest = ground + o.radius;

  std::vector<glm::dvec3> path(com.begin(), com.end());
  // Lead-in: back along the takeoff parabola to the floor; at rest before that.
  const double launch = reaches(com[T].y, v_takeoff.y, g, rest, false);  // < 0
  for (int f = 0; f < T; ++f) path[f] = along(com[T], v_takeoff, g, std::max((f - T) * dt, launch));
  // Lead-out: on along the landing parabola to the floor, then rolling to rest.
  const double touch = reaches(com[L].y, v_landing.y, g, rest, true);  // > 0
  const glm::dvec3 contact = along(com[L], v_landing, g, touch);
  const glm::dvec3 roll(v_landing.x, 0.0, v_landing.z);
  const double speed = glm::length(roll), stop = speed / o.rolling_decel;
  for (int f = L + 1; f < n; ++f) {
    const double tau = (f - L) * dt;
    if (tau <= touch) { path[f] = along(com[L], v_landing, g, tau); continue; }
    const double s = std::min(tau - touch, stop);
    const double distance = speed * s - 0.5 * o.rolling_decel * s * s;
    path[f] = speed > 0 ? contact + roll * (distance / speed) : contact;
    path[f].y = rest;
  }
  return path;
}

Motion sphere_motion(const Motion& m, const SphereOptions& options, ComModel model) {
  const FlightDetection d = detect_flights(m);
  const auto path = sphere_path(centre_of_mass_path(m, model), d.main(), m.frame_time, d.ground, options);
  Motion s;
  s.skeleton.joints.push_back(Joint{"Sphere", -1, {}, {Channel::Xposition, Channel::Yposition, Channel::Zposition}, 0, false});
  s.skeleton.channel_count = 3;
  s.frame_time = m.frame_time;
  s.frames = m.frames;
  s.metres_per_unit = m.metres_per_unit;
  s.values.resize(static_cast<std::size_t>(m.frames) * 3);
  for (int f = 0; f < m.frames; ++f)
    for (int a = 0; a < 3; ++a) s.values[f * 3 + a] = path[f][a];
  return s;
}

}  // namespace ballistic::stimulus
