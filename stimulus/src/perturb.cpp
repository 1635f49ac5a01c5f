#include "ballistic/stimulus/perturb.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "ballistic/core/names.h"
#include "ballistic/stimulus/appendix.h"

namespace ballistic::stimulus {

namespace {
constexpr core::NameTable<ErrorVariety, 5> kVarietyNames{{{ErrorVariety::None, "none"},
                                                        {ErrorVariety::Horizontal, "horizontal"},
                                                        {ErrorVariety::Vertical, "vertical"},
                                                        {ErrorVariety::Gravity, "gravity"},
                                                        {ErrorVariety::Composite, "composite"}}};
}  // namespace

std::string_view variety_name(ErrorVariety v) { return core::name_of(kVarietyNames, v); }
ErrorVariety parse_variety(std::string_view name) { return core::parse_name(kVarietyNames, name, "error variety"); }

namespace {
void check_range(const char* field, double value, double lo, double hi, const char* unit) {
  if (!std::isfinite(value) || value < lo || value > hi)
    throw std::invalid_argument(std::string(field) + " " + std::to_string(value) + " " + unit + " is outside [" +
                                std::to_string(lo) + ", " + std::to_string(hi) + "] " + unit);
}
}  // namespace

void validate(const ErrorSpec& s) {
  check_range("horizontal error", s.horizontal, -5.0, 5.0, "m/s");
  check_range("vertical error", s.vertical, -5.0, 5.0, "m/s");
  check_range("gravity", s.gravity, -50.0, -1.0, "m/s^2");
}

StimulusSummary apply_error(const SourceJump& source, const ErrorSpec& spec, Motion& out, StimulusWorkspace& ws) {
  validate(spec);
  const Motion& src = source.motion;
  const int T = source.flight.start_frame;
  const int L = source.flight.end_frame;
  const int m = L - T;
  const double dt = src.frame_time;
  const double t_m = m * dt;
  const int cc = src.skeleton.channel_count;
  const auto cols = src.skeleton.root_position_columns();
  const BallisticFit& fit = source.com_fit;
  const int ramp_a = static_cast<int>(std::lround(kRampStart / dt));
  const int ramp_b = static_cast<int>(std::lround(kRampEnd / dt));

  const bool horizontal = spec.variety == ErrorVariety::Horizontal || spec.variety == ErrorVariety::Composite;
  const bool vertical = spec.variety == ErrorVariety::Vertical || spec.variety == ErrorVariety::Composite;
  const bool warp = vertical || spec.variety == ErrorVariety::Gravity;
  const double e_v = vertical ? spec.vertical : 0.0;
  const double new_gravity = spec.variety == ErrorVariety::Gravity ? spec.gravity : fit.gravity;

  StimulusSummary summary;
  double t_n = t_m;
  int flight_rows = m;        // last output row of the flight, relative to T (time <= t_n)
  int rows_after_t = src.frames - 1 - T;
  summary.flight = source.flight;
  if (warp) {
    t_n = duration(fit.vertical_velocity, new_gravity, e_v, fit.rise);
    const int hold = vertical ? ramp_b : 0;
    if (vertical ? t_n < (ramp_b + 3) * dt : t_n < 6 * dt)
      throw std::domain_error("the error makes the flight " + std::to_string(t_n) +
                              " s long, too short for the error window");
    if ((t_n - hold * dt) >= 2.9 * (t_m - hold * dt))
      throw std::domain_error("the error makes the flight " + std::to_string(t_n) +
                              " s long: too much stretch of the source's " + std::to_string(t_m) + " s");
    flight_rows = static_cast<int>(std::floor(t_n / dt + 1e-9));
    rows_after_t = static_cast<int>(std::floor((t_n + (src.frames - 1 - L) * dt) / dt + 1e-9));
    summary.flight.end_frame = T + (flight_rows * dt >= t_n - 1e-9 ? flight_rows : flight_rows + 1);
  }
  summary.predicted_duration = t_n;

  // Output layout: the source's skeleton, its frames with the flight resized.
  const auto same_skeleton = [](const Skeleton& a, const Skeleton& b) {
    if (a.channel_count != b.channel_count || a.joints.size() != b.joints.size()) return false;
    for (std::size_t i = 0; i < a.joints.size(); ++i)
      if (a.joints[i].name != b.joints[i].name || a.joints[i].offset != b.joints[i].offset ||
          a.joints[i].channels != b.joints[i].channels || a.joints[i].parent != b.joints[i].parent)
        return false;
    return true;
  };
  if (!same_skeleton(out.skeleton, src.skeleton)) out.skeleton = src.skeleton;
  out.frame_time = src.frame_time;
  out.metres_per_unit = src.metres_per_unit;
  out.frames = T + rows_after_t + 1;
  out.values.resize(static_cast<std::size_t>(out.frames) * cc);

  const auto row = static_cast<std::size_t>(cc);
  if (warp) {
    std::copy_n(src.values.begin(), T * row, out.values.begin());
    timewarp(src, source.flight, fit, t_n, new_gravity, out, vertical ? ramp_b : 0);
  } else {
    std::copy(src.values.begin(), src.values.end(), out.values.begin());
  }
  if (spec.variety == ErrorVariety::None) return summary;

  // AddError and Deseam on the root of the flight rows.
  const auto n = static_cast<std::size_t>(flight_rows + 1);
  ws.root.resize(n);
  ws.base.resize(n);
  ws.u.resize(n);
  ws.v.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    auto r = out.frame(T + static_cast<int>(i));
    ws.root[i] = ws.base[i] = {r[cols[0]], r[cols[1]], r[cols[2]]};
  }
  if (horizontal) {
    const glm::dvec3 dir = fit.direction();
    add_error(spec.horizontal, dir, ramp_a, ramp_b, dt, ws.root, ws.u, ws.v);
    add_error(-spec.horizontal, dir, ramp_b + 1, flight_rows, dt, ws.root, ws.u, ws.v);
  }
  if (vertical) add_error(e_v, {0.0, 1.0, 0.0}, ramp_a, ramp_b, dt, ws.root, ws.u, ws.v);
  // The errors' displacement where the flight ends moves every later frame with it; a vertical
  // error still rising at e_v covers the part of a frame between the last flight row and t_n.
  glm::dvec3 landing_shift = ws.root[flight_rows] - ws.base[flight_rows];
  landing_shift.y += e_v * (t_n - flight_rows * dt);
  for (std::size_t i = 0; i < n; ++i) {
    auto r = out.frame(T + static_cast<int>(i));
    r[cols[0]] = ws.root[i].x; r[cols[1]] = ws.root[i].y; r[cols[2]] = ws.root[i].z;
  }
  const int first_after = T + flight_rows + 1;
  for (int f = first_after; f < out.frames; ++f) {
    auto r = out.frame(f);
    for (int a = 0; a < 3; ++a) r[cols[a]] += landing_shift[a];
  }
  if (warp && first_after < out.frames) {
    // The new flight lands at the source's landing height (Duration) but with its own vertical
    // velocity, V_i + G' t_n + E against the source's V_i + G t_m: the first 0.1 s after landing
    // take up the difference (Deseam, mirrored), so the flight itself stays ballistic.
    const double dv = (new_gravity * t_n + e_v) - fit.gravity * t_m;
    const auto after = static_cast<std::size_t>(out.frames - first_after);
    ws.root.resize(after);
    for (std::size_t i = 0; i < after; ++i) {
      auto r = out.frame(first_after + static_cast<int>(i));
      ws.root[i] = {r[cols[0]], r[cols[1]], r[cols[2]]};
    }
    deseam_after_landing(dv, (flight_rows + 1) * dt - t_n, kLandingSeam, dt, ws.root);
    for (std::size_t i = 0; i < after; ++i) out.frame(first_after + static_cast<int>(i))[cols[1]] = ws.root[i].y;
  }
  return summary;
}

Motion apply_error(const SourceJump& source, const ErrorSpec& spec) {
  Motion out;
  StimulusWorkspace ws;
  apply_error(source, spec, out, ws);
  return out;
}

}  // namespace ballistic::stimulus
