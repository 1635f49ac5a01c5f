#include "ballistic/stimulus/perturb.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "ballistic/stimulus/appendix.h"

namespace ballistic::stimulus {

namespace {

// What an error does to one source: which routines run, and the new flight's timing.
struct ErrorPlan {
  GroundAxis ground = GroundAxis::None;  // where the ground-plane velocity error goes
  bool vertical = false, warp = false;
  double e_v = 0;           // m/s, the vertical error
  double new_gravity = 0;   // m/s^2, of the shown flight
  double t_m = 0, t_n = 0;  // s, the source's flight and Duration's new one
  double t_w = 0;           // s, the shown flight: t_n rounded to whole frames
  int ramp_a = 0, ramp_b = 0;  // frames after takeoff where the error ramps in
  int flight_rows = 0;      // the landing frame, relative to takeoff (t_w / frame_time)
  int rows_after_t = 0;     // output rows after the takeoff frame
};

ErrorPlan plan_error(const SourceJump& source, const ErrorSpec& spec, StimulusSummary& summary) {
  const Motion& src = source.motion;
  const int T = source.flight.start_frame, L = source.flight.end_frame;
  const double dt = src.frame_time;
  ErrorPlan p;
  const VarietyTraits& traits = stimulus::traits(spec.variety);
  p.ground = traits.ground;
  p.vertical = traits.vertical;
  p.warp = p.vertical || traits.gravity;
  p.e_v = p.vertical ? spec.vertical : 0.0;
  p.new_gravity = traits.gravity ? spec.gravity : source.com_fit.gravity;
  p.ramp_a = static_cast<int>(std::lround(kRampStart / dt));
  p.ramp_b = static_cast<int>(std::lround(kRampEnd / dt));
  p.t_m = p.t_n = p.t_w = (L - T) * dt;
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
    p.flight_rows = static_cast<int>(std::lround(p.t_n / dt));
    p.t_w = p.flight_rows * dt;
    p.rows_after_t = p.flight_rows + (src.frames - 1 - L);
    summary.flight.end_frame = T + p.flight_rows;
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
    timewarp(src, source.flight, source.com_fit, p.t_w, p.new_gravity, out, p.vertical ? p.ramp_b : 0);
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
  if (p.ground != GroundAxis::None) {
    const glm::dvec3 along = source.com_fit.direction();
    const glm::dvec3 dir = p.ground == GroundAxis::Along ? along : glm::dvec3(along.z, 0.0, -along.x);  // across: up x along
    add_error(spec.horizontal, dir, p.ramp_a, p.ramp_b, dt, ws.root, ws.u, ws.v);
    add_error(-spec.horizontal, dir, p.ramp_b + 1, p.flight_rows, dt, ws.root, ws.u, ws.v);
  }
  if (p.vertical) add_error(p.e_v, {0.0, 1.0, 0.0}, p.ramp_a, p.ramp_b, dt, ws.root, ws.u, ws.v);
  const glm::dvec3 landing_shift = ws.root[p.flight_rows] - ws.base[p.flight_rows];
  for (std::size_t i = 0; i < n; ++i) {
    auto r = out.frame(T + static_cast<int>(i));
    r[cols[0]] = ws.root[i].x; r[cols[1]] = ws.root[i].y; r[cols[2]] = ws.root[i].z;
  }
  for (int f = T + p.flight_rows + 1; f < out.frames; ++f) {
    auto r = out.frame(f);
    for (int a = 0; a < 3; ++a) r[cols[a]] += landing_shift[a];
  }
}

// The warped flight lands on the landing frame at about the source's height (Duration; the
// rounding to whole frames leaves a few millimetres) with its own vertical velocity, V_i + G' t_w
// + E against the source's V_i + G t_m. The frames after landing are put back at the source's
// height, and the seam is closed before them (Paper) or after them (AfterLanding).
void close_landing_seam(const SourceJump& source, const ErrorPlan& p, Deseam where, Motion& out, StimulusWorkspace& ws) {
  if (!p.warp) return;
  const int T = source.flight.start_frame, landing = T + p.flight_rows;
  const double dt = out.frame_time;
  const int col = out.skeleton.root_position_columns()[1];
  const double dy = out.frame(landing)[col] - source.motion.frame(source.flight.end_frame)[col];
  const double dv = (p.new_gravity * p.t_w + p.e_v) - source.com_fit.gravity * p.t_m;
  for (int f = landing + 1; f < out.frames; ++f) out.frame(f)[col] -= dy;
  const int first = where == Deseam::Paper ? T : landing;
  const int last = where == Deseam::Paper ? landing : out.frames - 1;
  ws.root.resize(static_cast<std::size_t>(last - first + 1));
  for (int f = first; f <= last; ++f) ws.root[f - first] = {0.0, out.frame(f)[col], 0.0};
  if (where == Deseam::Paper) deseam(-dy, -dv, paper_seam_start(p.vertical, p.t_w), p.t_w, dt, ws.root);
  else deseam_after_landing(dy, dv, kLandingSeam, dt, ws.root);
  for (int f = first; f <= last; ++f) out.frame(f)[col] = ws.root[f - first].y;
}

}  // namespace

StimulusSummary apply_error(const SourceJump& source, const ErrorSpec& spec, Motion& out, StimulusWorkspace& ws) {
  validate(spec);
  StimulusSummary summary;
  const ErrorPlan plan = plan_error(source, spec, summary);
  layout_output(source, plan, out);
  if (spec.variety == ErrorVariety::None) return summary;
  add_root_errors(source, spec, plan, out, ws);
  close_landing_seam(source, plan, spec.deseam, out, ws);
  return summary;
}

Motion apply_error(const SourceJump& source, const ErrorSpec& spec) {
  Motion out;
  StimulusWorkspace ws;
  apply_error(source, spec, out, ws);
  return out;
}

}  // namespace ballistic::stimulus
