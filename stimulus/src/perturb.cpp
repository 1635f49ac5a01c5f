#include "ballistic/stimulus/perturb.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "ballistic/stimulus/appendix.h"

namespace ballistic {

std::string_view variety_name(ErrorVariety v) {
  switch (v) {
    case ErrorVariety::None: return "none";
    case ErrorVariety::Horizontal: return "horizontal";
    case ErrorVariety::Vertical: return "vertical";
    case ErrorVariety::Gravity: return "gravity";
    case ErrorVariety::Composite: return "composite";
  }
  return "?";
}

ErrorVariety parse_variety(std::string_view name) {
  for (ErrorVariety v : {ErrorVariety::None, ErrorVariety::Horizontal, ErrorVariety::Vertical, ErrorVariety::Gravity,
                         ErrorVariety::Composite})
    if (variety_name(v) == name) return v;
  throw std::invalid_argument("unknown error variety '" + std::string(name) +
                              "' (expected none, horizontal, vertical, gravity or composite)");
}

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
  const int cc = src.skeleton.channel_count;
  const auto cols = src.skeleton.root_position_columns();
  const BallisticFit& fit = source.com_fit;
  const int ramp_a = static_cast<int>(std::lround(kRampStart / dt));
  const int ramp_b = static_cast<int>(std::lround(kRampEnd / dt));

  const bool horizontal = spec.variety == ErrorVariety::Horizontal || spec.variety == ErrorVariety::Composite;
  const bool vertical = spec.variety == ErrorVariety::Vertical || spec.variety == ErrorVariety::Composite;
  const bool warp = vertical || spec.variety == ErrorVariety::Gravity;

  StimulusSummary summary;
  summary.predicted_duration = m * dt;
  int new_m = m;
  double new_gravity = fit.gravity;
  if (warp) {
    const double e = vertical ? spec.vertical : 0.0;
    if (spec.variety == ErrorVariety::Gravity) new_gravity = spec.gravity;
    summary.predicted_duration = duration(fit.vertical_velocity, new_gravity, e, fit.rise);
    new_m = static_cast<int>(std::lround(summary.predicted_duration / dt));
    if (new_m < ramp_b + 3)
      throw std::domain_error("the error makes the flight " + std::to_string(summary.predicted_duration) +
                              " s long, too short for the 0.2 s error window");
    if (new_m >= 3 * m - 1)
      throw std::domain_error("the error makes the flight " + std::to_string(summary.predicted_duration) +
                              " s long, more than 3 times the source's " + std::to_string(m * dt) + " s");
  }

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
  out.frames = src.frames + (new_m - m);
  out.values.resize(static_cast<std::size_t>(out.frames) * cc);

  const auto row_bytes = static_cast<std::size_t>(cc);
  std::copy_n(src.values.begin(), static_cast<std::size_t>(T) * row_bytes, out.values.begin());
  if (warp) timewarp(src, source.flight, fit, new_m, new_gravity, out);
  else std::copy_n(src.values.begin() + T * row_bytes, (m + 1) * row_bytes, out.values.begin() + T * row_bytes);
  summary.flight = {T, T + new_m};

  if (spec.variety != ErrorVariety::None) {
    const auto n = static_cast<std::size_t>(new_m + 1);
    ws.root.resize(n);
    ws.u.resize(n);
    ws.v.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      auto row = out.frame(T + static_cast<int>(i));
      ws.root[i] = {row[cols[0]], row[cols[1]], row[cols[2]]};
    }
    if (horizontal) {
      const glm::dvec3 dir = fit.direction();
      add_error(spec.horizontal, dir, ramp_a, ramp_b, dt, ws.root, ws.u, ws.v);
      add_error(-spec.horizontal, dir, ramp_b + 1, new_m, dt, ws.root, ws.u, ws.v);
    }
    if (vertical) add_error(spec.vertical, {0.0, 1.0, 0.0}, ramp_a, ramp_b, dt, ws.root, ws.u, ws.v);
    if (warp) {
      const auto src_y = [&](int f) { return src.frame(f)[cols[1]]; };
      const double dy = src_y(L) - ws.root[new_m].y;
      const double dv = (src_y(L) - src_y(L - 1)) / dt - (ws.root[new_m].y - ws.root[new_m - 1].y) / dt;
      deseam(dy, dv, ramp_b, new_m, dt, ws.root);
    }
    for (std::size_t i = 0; i < n; ++i) {
      auto row = out.frame(T + static_cast<int>(i));
      row[cols[0]] = ws.root[i].x; row[cols[1]] = ws.root[i].y; row[cols[2]] = ws.root[i].z;
    }
  }

  // After the flight: the source's frames, moved by the landing offset.
  const auto landing = out.frame(T + new_m);
  const auto src_landing = src.frame(L);
  const glm::dvec3 offset(landing[cols[0]] - src_landing[cols[0]], landing[cols[1]] - src_landing[cols[1]],
                          landing[cols[2]] - src_landing[cols[2]]);
  for (int k = 1; L + k < src.frames; ++k) {
    const auto s = src.frame(L + k);
    auto o = out.frame(T + new_m + k);
    std::copy(s.begin(), s.end(), o.begin());
    for (int a = 0; a < 3; ++a) o[cols[a]] += offset[a];
  }
  return summary;
}

Motion apply_error(const SourceJump& source, const ErrorSpec& spec) {
  Motion out;
  StimulusWorkspace ws;
  apply_error(source, spec, out, ws);
  return out;
}

}  // namespace ballistic
