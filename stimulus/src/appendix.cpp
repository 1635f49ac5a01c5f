#include "ballistic/stimulus/appendix.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ballistic::stimulus {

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
// The shorter way round between two angles a frame apart (they never differ by a full turn).
double wrap_degrees(double d) {
  while (d > 180.0) d -= 360.0;
  while (d < -180.0) d += 360.0;
  return d;
}
}  // namespace

void timewarp(const Motion& src, const FlightPhase& flight, const BallisticFit& fit, double new_duration,
              double new_gravity, Motion& out, int hold_frames) {
  const int T = flight.start_frame;
  const int m = flight.end_frame - flight.start_frame;
  const double dt = src.frame_time;
  const double t_m = m * dt, t_n = new_duration;
  const double hold = hold_frames * dt;
  if (m < 1 || !(t_n > hold) || hold_frames < 0 || hold_frames >= m)
    throw std::invalid_argument("timewarp: the held frames must lie inside both flights");
  // After the held part, time is stretched by k, with slope 1 at both ends of the stretch.
  const double k = (t_n - hold) / (t_m - hold);
  if (!(k < 3.0)) throw std::domain_error("timewarp: stretching a flight more than 3 times is not supported");
  const int rows = out.frames - T;
  if (rows < 1 || static_cast<std::size_t>(out.frames) * src.skeleton.channel_count > out.values.size())
    throw std::invalid_argument("timewarp: output too small");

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
  // Where the new flight's ballistic part lands, relative to where the source's does.
  const glm::dvec3 landing_offset = ballistic(t_n, new_gravity) - ballistic(t_m, fit.gravity);
  const int last = src.frames - 1;

  for (int j = 0; j < rows; ++j) {
    const double tau = j * dt;                   // output time since takeoff
    const bool in_flight = tau <= t_n + 1e-12;
    double sigma;                                // source time since takeoff
    if (!in_flight) {
      sigma = t_m + (tau - t_n);
    } else if (tau <= hold) {
      sigma = tau;
    } else {
      const double u = (tau - hold) / (t_n - hold);
      // Ease-in/ease-out map: h(0)=0, h(1)=1, h'(0)=h'(1)=k, so dsigma/dtau = 1 at both ends.
      const double h = u * u * (3.0 - 2.0 * u) + k * u * (1.0 - u) * (1.0 - u) - k * u * u * (1.0 - u);
      sigma = hold + h * (t_m - hold);
    }
    const double s = T + sigma / dt;             // fractional source frame
    int i0 = static_cast<int>(std::floor(s + 1e-9));
    i0 = std::clamp(i0, 0, last);
    const double w = i0 < last ? std::max(0.0, s - i0) : 0.0;
    const int i1 = std::min(i0 + 1, last);
    const auto a = src.frame(i0), b = src.frame(i1);
    auto o = out.frame(T + j);
    for (const Joint& joint : src.skeleton.joints)
      for (std::size_t c = 0; c < joint.channels.size(); ++c) {
        const int col = joint.first_channel + static_cast<int>(c);
        const double step = is_rotation(joint.channels[c]) ? wrap_degrees(b[col] - a[col]) : b[col] - a[col];
        o[col] = a[col] + w * step;
      }
    const glm::dvec3 src_root = root_at(i0) + w * (root_at(i1) - root_at(i0));
    glm::dvec3 p;
    if (in_flight) p = origin + ballistic(tau, new_gravity) + (src_root - origin - ballistic(sigma, fit.gravity));
    else p = src_root + landing_offset;
    o[cols[0]] = p.x; o[cols[1]] = p.y; o[cols[2]] = p.z;
  }
}

namespace {
// The paper's Deseam cubic at u in [0, 1] over a window of w seconds.
double seam_cubic(double dy, double dv, double w, double u) {
  return ((-2.0 * dy + w * dv) * u + (3.0 * dy - w * dv)) * u * u;
}
}  // namespace

void deseam(double dy, double dv, double t_a, double t_b, double dt, std::span<glm::dvec3> root) {
  const double w = t_b - t_a;
  if (!(w > 0.0)) throw std::invalid_argument("deseam: the window must have positive length");
  for (std::size_t i = 0; i < root.size(); ++i) {
    const double t = i * dt;
    if (t < t_a - 1e-9 * w || t > t_b + 1e-9 * w) continue;
    root[i].y += seam_cubic(dy, dv, w, (t - t_a) / w);
  }
}

void deseam_after_landing(double dy, double dv, double w, double dt, std::span<glm::dvec3> root) {
  if (!(w > 0.0)) throw std::invalid_argument("deseam: the window must have positive length");
  for (std::size_t i = 1; i < root.size(); ++i) {
    const double tau = i * dt;  // seconds after landing
    if (tau > w) break;
    root[i].y += seam_cubic(dy, -dv, w, 1.0 - tau / w);
  }
}

}  // namespace ballistic::stimulus
