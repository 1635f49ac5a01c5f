#include "ballistic/stimulus/appendix.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace ballistic {

void rampin(double e, int a, int b, std::span<double> u) {
  const int n = static_cast<int>(u.size());
  for (int i = 0; i < n; ++i) {
    if (i <= a) u[i] = 0.0;
    else if (i >= b) u[i] = e;
    else u[i] = e * smoothstep(static_cast<double>(i - a) / (b - a));
  }
}

void get_position(std::span<const double> u, double dt, std::span<double> v) {
  if (v.empty()) return;
  v[0] = 0.0;
  for (std::size_t i = 1; i < v.size(); ++i) v[i] = v[i - 1] + 0.5 * (u[i - 1] + u[i]) * dt;
}

void add_error(double e, const glm::dvec3& d, int a, int b, double dt, std::span<glm::dvec3> root,
               std::span<double> u, std::span<double> v) {
  const std::size_t n = root.size();
  rampin(e, a, b, u.first(n));
  get_position(u.first(n), dt, v.first(n));
  for (std::size_t i = 0; i < n; ++i) root[i] += v[i] * d;
}

double duration(double vi, double g, double e, double dy) {
  if (!(g < 0.0)) throw std::domain_error("gravity must be negative (downwards), got " + std::to_string(g) + " m/s^2");
  const double b = vi + e;
  const double disc = b * b + 2.0 * g * (0.15 * e + dy);
  if (disc < 0.0)
    throw std::domain_error("the jump never comes back down: takeoff vertical velocity " + std::to_string(vi) +
                            " m/s with error " + std::to_string(e) + " m/s cannot reach its landing height");
  const double t = (b + std::sqrt(disc)) / (-g);
  if (!(t > 0.0)) throw std::domain_error("the jump has no positive flight time");
  return t;
}

namespace {
double wrap_degrees(double d) {
  d = std::fmod(d + 180.0, 360.0);
  if (d < 0.0) d += 360.0;
  return d - 180.0;
}
}  // namespace

void timewarp(const Motion& src, const FlightPhase& flight, const BallisticFit& fit, int new_frames,
              double new_gravity, Motion& out) {
  const int T = flight.start_frame;
  const int m = flight.end_frame - flight.start_frame;
  const int cc = src.skeleton.channel_count;
  const double dt = src.frame_time;
  if (m < 1 || new_frames < 1) throw std::invalid_argument("timewarp: the flight needs at least one frame");
  if (static_cast<std::size_t>(T + new_frames + 1) * cc > out.values.size())
    throw std::invalid_argument("timewarp: output too small");
  const double k = static_cast<double>(new_frames) / m;  // t_n / t_m
  if (!(k < 3.0)) throw std::domain_error("timewarp: stretching a flight more than 3 times is not supported");

  const auto cols = src.skeleton.root_position_columns();
  const auto root_at = [&](int f) {
    auto row = src.frame(f);
    return glm::dvec3(row[cols[0]], row[cols[1]], row[cols[2]]);
  };
  const glm::dvec3 origin = root_at(T);
  const auto ballistic = [&](double t, double g) {
    return glm::dvec3(fit.horizontal_velocity.x * t, fit.vertical_velocity * t + 0.5 * g * t * t,
                      fit.horizontal_velocity.y * t);
  };
  const auto residual = [&](int i) { return root_at(T + i) - origin - ballistic(i * dt, fit.gravity); };

  for (int j = 0; j <= new_frames; ++j) {
    const double u = static_cast<double>(j) / new_frames;
    // Ease-in/ease-out map with slope 1 (in frames) at both ends: h(0)=0, h(1)=1, h'(0)=h'(1)=k.
    const double h = u * u * (3.0 - 2.0 * u) + k * u * (1.0 - u) * (1.0 - u) - k * u * u * (1.0 - u);
    const double s = h * m;
    int i0 = static_cast<int>(std::floor(s));
    if (i0 < 0) i0 = 0;
    if (i0 > m - 1) i0 = m - 1;
    const double w = s - i0;
    const auto a = src.frame(T + i0), b = src.frame(T + i0 + 1);
    auto o = out.frame(T + j);
    for (const Joint& joint : src.skeleton.joints)
      for (std::size_t k = 0; k < joint.channels.size(); ++k) {
        const int c = joint.first_channel + static_cast<int>(k);
        const double step = is_rotation(joint.channels[k]) ? wrap_degrees(b[c] - a[c]) : b[c] - a[c];
        o[c] = a[c] + w * step;
      }
    const glm::dvec3 r = residual(i0) + w * (residual(i0 + 1) - residual(i0));
    const glm::dvec3 p = origin + ballistic(j * dt, new_gravity) + r;
    o[cols[0]] = p.x; o[cols[1]] = p.y; o[cols[2]] = p.z;
  }
}

void deseam(double dy, double dv, int a, int b, double dt, std::span<glm::dvec3> root) {
  const int n = b - a;
  if (n < 2 || b >= static_cast<int>(root.size()) || a < 0)
    throw std::invalid_argument("deseam: the window needs at least 2 frames inside the flight");
  const double h = 1.0 / n;
  const double a1 = 1.0 - (1.0 - h) * (1.0 - h) * (1.0 - h);
  const double a2 = 1.0 - (1.0 - h) * (1.0 - h);
  const double p = (dv * dt - dy * a2) / (a1 - a2);
  const double q = dy - p;
  for (int i = a; i <= b; ++i) {
    const double u = static_cast<double>(i - a) / n;
    root[i].y += (p * u + q) * u * u;
  }
}

}  // namespace ballistic
