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

namespace {

// What an error does to one source: which routines run, and the new flight's timing.
struct ErrorPlan {
  bool horizontal = false, vertical = false, warp = false;
  double e_v = 0;           // m/s, the vertical error
  double new_gravity = 0;   // m/s^2, of the shown flight
  double t_m = 0, t_n = 0;  // s, the source's and the new flight's duration
  int ramp_a = 0, ramp_b = 0;  // frames after takeoff where the error ramps in
  int flight_rows = 0;      // last output row of the flight, relative to takeoff (time <= t_n)
  int rows_after_t = 0;     // output rows after the takeoff frame
};

ErrorPlan plan_error(const SourceJump& source, const ErrorSpec& spec, StimulusSummary& summary) {
  const Motion& src = source.motion;
  const int T = source.flight.start_frame, L = source.flight.end_frame;
  const double dt = src.frame_time;
  ErrorPlan p;
  p.horizontal = spec.variety == ErrorVariety::Horizontal || spec.variety == ErrorVariety::Composite;
  p.vertical = spec.variety == ErrorVariety::Vertical || spec.variety == ErrorVariety::Composite;
  p.warp = p.vertical || spec.variety == ErrorVariety::Gravity;
  p.e_v = p.vertical ? spec.vertical : 0.0;
  p.new_gravity = spec.variety == ErrorVariety::Gravity ? spec.gravity : source.com_fit.gravity;
  p.ramp_a = static_cast<int>(std::lround(kRampStart / dt));
  p.ramp_b = static_cast<int>(std::lround(kRampEnd / dt));
  p.t_m = p.t_n = (L - T) * dt;
  p.flight_rows = L - T;
  p.rows_after_t = src.frames - 1 - T;
  summary.flight = source.flight;
  if (p.warp) {
    p.t_n = duration(source.com_fit.vertical_velocity, p.new_gravity, p.e_v, source.com_fit.rise);
    const int hold = p.vertical ? p.ramp_b : 0;
    if (p.vertical ? p.t_n < (p.ramp_b + 3) * dt : p.t_n < 6 * dt)
      throw std::domain_error("the error makes the flight " + std::to_string(p.t_n) + " s long, too short for the error window");
    if ((p.t_n - hold * dt) >= 2.9 * (p.t_m - hold * dt))
      throw std::domain_error("the error makes the flight " + std::to_string(p.t_n) + " s long: too much stretch of the source's " +
                              std::to_string(p.t_m) + " s");
    p.flight_rows = static_cast<int>(std::floor(p.t_n / dt + 1e-9));
    p.rows_after_t = static_cast<int>(std::floor((p.t_n + (src.frames - 1 - L) * dt) / dt + 1e-9));
    summary.flight.end_frame = T + (p.flight_rows * dt >= p.t_n - 1e-9 ? p.flight_rows : p.flight_rows + 1);
  }
  summary.predicted_duration = p.t_n;
  return p;
}

bool same_skeleton(const Skeleton& a, const Skeleton& b) {
  if (a.channel_count != b.channel_count || a.joints.size() != b.joints.size()) return false;
  for (std::size_t i = 0; i < a.joints.size(); ++i)
    if (a.joints[i].name != b.joints[i].name || a.joints[i].offset != b.joints[i].offset ||
        a.joints[i].channels != b.joints[i].channels || a.joints[i].parent != b.joints[i].parent)
      return false;
  return true;
}

// The output: the source's skeleton and frames, the flight resized and (warp) time-warped.
void layout_output(const SourceJump& source, const ErrorPlan& p, Motion& out) {
  const Motion& src = source.motion;
  const int T = source.flight.start_frame;
  if (!same_skeleton(out.skeleton, src.skeleton)) out.skeleton = src.skeleton;
  out.frame_time = src.frame_time;
  out.metres_per_unit = src.metres_per_unit;
  out.frames = T + p.rows_after_t + 1;
  const auto row = static_cast<std::size_t>(src.skeleton.channel_count);
  out.values.resize(static_cast<std::size_t>(out.frames) * row);
  if (p.warp) {
    std::copy_n(src.values.begin(), T * row, out.values.begin());
    timewarp(src, source.flight, source.com_fit, p.t_n, p.new_gravity, out, p.vertical ? p.ramp_b : 0);
  } else {
    std::copy(src.values.begin(), src.values.end(), out.values.begin());
  }
}

// AddError on the root of the flight rows; the displacement where the flight ends moves every
// later frame with it.
void add_root_errors(const SourceJump& source, const ErrorSpec& spec, const ErrorPlan& p, Motion& out, StimulusWorkspace& ws) {
  const int T = source.flight.start_frame;
  const double dt = out.frame_time;
  const auto cols = out.skeleton.root_position_columns();
  const auto n = static_cast<std::size_t>(p.flight_rows + 1);
  ws.root.resize(n);
  ws.base.resize(n);
  ws.u.resize(n);
  ws.v.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    auto r = out.frame(T + static_cast<int>(i));
    ws.root[i] = ws.base[i] = {r[cols[0]], r[cols[1]], r[cols[2]]};
  }
  if (p.horizontal) {
    const glm::dvec3 dir = source.com_fit.direction();
    add_error(spec.horizontal, dir, p.ramp_a, p.ramp_b, dt, ws.root, ws.u, ws.v);
    add_error(-spec.horizontal, dir, p.ramp_b + 1, p.flight_rows, dt, ws.root, ws.u, ws.v);
  }
  if (p.vertical) add_error(p.e_v, {0.0, 1.0, 0.0}, p.ramp_a, p.ramp_b, dt, ws.root, ws.u, ws.v);
  // A vertical error still rising at e_v covers the part of a frame between the last flight
  // row and t_n.
  glm::dvec3 landing_shift = ws.root[p.flight_rows] - ws.base[p.flight_rows];
  landing_shift.y += p.e_v * (p.t_n - p.flight_rows * dt);
  for (std::size_t i = 0; i < n; ++i) {
    auto r = out.frame(T + static_cast<int>(i));
    r[cols[0]] = ws.root[i].x; r[cols[1]] = ws.root[i].y; r[cols[2]] = ws.root[i].z;
  }
  for (int f = T + p.flight_rows + 1; f < out.frames; ++f) {
    auto r = out.frame(f);
    for (int a = 0; a < 3; ++a) r[cols[a]] += landing_shift[a];
  }
}

// The new flight lands at the source's landing height (Duration) but with its own vertical
// velocity, V_i + G' t_n + E against the source's V_i + G t_m: the first 0.1 s after landing take
// up the difference (Deseam, mirrored), so the flight itself stays ballistic.
void deseam_landing(const SourceJump& source, const ErrorPlan& p, Motion& out, StimulusWorkspace& ws) {
  const int first_after = source.flight.start_frame + p.flight_rows + 1;
  if (!p.warp || first_after >= out.frames) return;
  const double dt = out.frame_time;
  const auto cols = out.skeleton.root_position_columns();
  const double dv = (p.new_gravity * p.t_n + p.e_v) - source.com_fit.gravity * p.t_m;
  const auto after = static_cast<std::size_t>(out.frames - first_after);
  ws.root.resize(after);
  for (std::size_t i = 0; i < after; ++i) {
    auto r = out.frame(first_after + static_cast<int>(i));
    ws.root[i] = {r[cols[0]], r[cols[1]], r[cols[2]]};
  }
  deseam_after_landing(dv, (p.flight_rows + 1) * dt - p.t_n, kLandingSeam, dt, ws.root);
  for (std::size_t i = 0; i < after; ++i) out.frame(first_after + static_cast<int>(i))[cols[1]] = ws.root[i].y;
}

}  // namespace

StimulusSummary apply_error(const SourceJump& source, const ErrorSpec& spec, Motion& out, StimulusWorkspace& ws) {
  validate(spec);
  StimulusSummary summary;
  const ErrorPlan plan = plan_error(source, spec, summary);
  layout_output(source, plan, out);
  if (spec.variety == ErrorVariety::None) return summary;
  add_root_errors(source, spec, plan, out, ws);
  deseam_landing(source, plan, out, ws);
  return summary;
}

Motion apply_error(const SourceJump& source, const ErrorSpec& spec) {
  Motion out;
  StimulusWorkspace ws;
  apply_error(source, spec, out, ws);
  return out;
}

}  // namespace ballistic::stimulus
