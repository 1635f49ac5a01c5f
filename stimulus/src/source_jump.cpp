#include "ballistic/stimulus/source_jump.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>

#include "ballistic/stimulus/kinematics.h"
#include "ballistic/stimulus/perturb.h"

namespace ballistic::stimulus {

double BallisticFit::horizontal_speed() const { return glm::length(horizontal_velocity); }

glm::dvec3 BallisticFit::direction() const {
  const double s = horizontal_speed();
  if (s <= 0.0) return {1.0, 0.0, 0.0};
  return {horizontal_velocity.x / s, 0.0, horizontal_velocity.y / s};
}

BallisticFit fit_ballistic(std::span<const glm::dvec3> p, int first, int last, double dt) {
  if (first < 0 || last >= static_cast<int>(p.size()) || last - first < 2)
    throw std::invalid_argument("fit_ballistic: need at least 3 frames inside the trajectory");
  // Normal equations of least squares in t (s from the first frame).
  double s0 = 0, s1 = 0, s2 = 0, s3 = 0, s4 = 0;
  glm::dvec3 b0(0.0), b1(0.0);
  double b2y = 0;
  for (int i = first; i <= last; ++i) {
    const double t = (i - first) * dt;
    s0 += 1; s1 += t; s2 += t * t; s3 += t * t * t; s4 += t * t * t * t;
    b0 += p[i]; b1 += t * p[i]; b2y += t * t * p[i].y;
  }
  BallisticFit fit;
  // Horizontal: x = a + v t.
  const double det = s0 * s2 - s1 * s1;
  fit.horizontal_velocity = {(s0 * b1.x - s1 * b0.x) / det, (s0 * b1.z - s1 * b0.z) / det};
  // Vertical: y = a + b t + c t^2.
  const glm::dmat3 a(s0, s1, s2, s1, s2, s3, s2, s3, s4);  // symmetric
  const glm::dvec3 coef = glm::inverse(a) * glm::dvec3(b0.y, b1.y, b2y);
  fit.vertical_velocity = coef.y;
  fit.gravity = 2.0 * coef.z;
  const double tl = (last - first) * dt;
  fit.rise = coef.y * tl + coef.z * tl * tl;
  return fit;
}

SourceJump prepare_source(Motion motion, const SourceJumpOptions& options) {
  const auto cols = motion.skeleton.root_position_columns();
  if (cols[0] < 0 || cols[1] < 0 || cols[2] < 0)
    throw std::runtime_error("the root joint has no Xposition, Yposition and Zposition channels");
  SourceJump s;
  const FlightDetection d = detect_flights(motion, options.flight);
  s.ground = d.ground;
  s.flight_count = static_cast<int>(d.flights.size());
  s.flight = d.main();
  const double dt = motion.frame_time;
  const int needed = static_cast<int>(std::ceil(kRampEnd / dt - 1e-9)) + 3;
  if (s.flight.end_frame - s.flight.start_frame < needed)
    throw std::runtime_error("the flight phase lasts " + std::to_string(s.flight.duration(dt)) +
                             " s, too short for the 0.2 s error window");
  const auto com = centre_of_mass_path(motion, options.com);
  s.com_fit = fit_ballistic(com, s.flight.start_frame, s.flight.end_frame, dt);
  std::vector<glm::dvec3> root(motion.frames);
  for (int f = 0; f < motion.frames; ++f) {
    auto row = motion.frame(f);
    root[f] = {row[cols[0]], row[cols[1]], row[cols[2]]};
  }
  s.root_fit = fit_ballistic(root, s.flight.start_frame, s.flight.end_frame, dt);
  if (!(s.com_fit.gravity < 0.0))
    throw std::runtime_error("the flight phase is not ballistic: fitted gravity " + std::to_string(s.com_fit.gravity) +
                             " m/s^2 is not downwards");
  s.motion = std::move(motion);
  return s;
}

}  // namespace ballistic::stimulus
