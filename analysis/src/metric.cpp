#include "ballistic/core/numbers.h"
#include "ballistic/analysis/metric.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <map>
#include <stdexcept>

#include <glm/geometric.hpp>

#include "ballistic/stimulus/centre_of_mass.h"
#include "ballistic/stimulus/flight.h"
#include "ballistic/stimulus/kinematics.h"
#include "ballistic/stimulus/source_jump.h"

namespace ballistic::analysis {

MetricThresholds MetricThresholds::parse_tsv(std::string_view text, std::string_view source) {
  MetricThresholds t;
  const std::map<std::string, double*, std::less<>> fields = {
      {"window", &t.window},           {"gravity", &t.gravity},           {"h_err_lower", &t.h_err_lower},
      {"h_err_upper", &t.h_err_upper}, {"v_err_lower", &t.v_err_lower},   {"v_err_upper", &t.v_err_upper},
      {"g_eff_lower", &t.g_eff_lower}, {"g_eff_upper", &t.g_eff_upper},   {"flight_clearance", &t.flight_clearance}};
  // Rows the paper's table also carries that the metric does not use.
  const std::vector<std::string_view> ignored = {"capture_rate", "display_rate", "error_window_start", "error_window_end"};
  const auto fail = [&](int line, const std::string& why) {
    throw std::invalid_argument(std::string(source) + ":" + std::to_string(line) + ": " + why);
  };
  int line_no = 0;
  bool header = false;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line.empty() || line.front() == '#') { if (end == text.size()) break; continue; }
    const std::size_t tab = line.find('\t');
    const std::string_view name = line.substr(0, tab);
    if (!header) {
      if (name != "name") fail(line_no, "expected a header line starting with 'name'");
      header = true;
      continue;
    }
    if (tab == std::string_view::npos) fail(line_no, "expected name<TAB>value");
    std::string_view value = line.substr(tab + 1);
    value = value.substr(0, value.find('\t'));
    if (std::find(ignored.begin(), ignored.end(), name) != ignored.end()) continue;
    const auto it = fields.find(name);
    if (it == fields.end()) fail(line_no, "unknown constant '" + std::string(name) + "'");
    const std::optional<double> read = core::parse_double(value);
    const double v = read.value_or(0.0);
    if (!read || !std::isfinite(v))
      fail(line_no, std::string(name) + ": '" + std::string(value) + "' is not a number");
    *it->second = v;
    if (end == text.size()) break;
  }
  if (!header) throw std::invalid_argument(std::string(source) + ": no header line");
  const auto check = [&](bool ok, const char* why) { if (!ok) throw std::invalid_argument(std::string(source) + ": " + why); };
  check(t.window > 0, "window must be positive");
  check(t.h_err_lower < 0 && t.h_err_upper > 0, "h_err bounds must straddle 0");
  check(t.v_err_lower < 0 && t.v_err_upper > 0, "v_err bounds must straddle 0");
  check(t.g_eff_lower < t.g_eff_upper, "g_eff_lower must be below g_eff_upper");
  check(t.flight_clearance > 0, "flight_clearance must be positive");
  return t;
}

double composite_error(double h_err, double v_err, const MetricThresholds& th) {
  const double hd = h_err > 0 ? th.h_err_upper : -th.h_err_lower;
  const double vd = v_err > 0 ? th.v_err_upper : -th.v_err_lower;
  return (h_err / hd) * (h_err / hd) + (v_err / vd) * (v_err / vd);
}

MetricResult evaluate_metric(const stimulus::Motion& m, const MetricThresholds& th) {

  if (m.frames < 3) throw std::runtime_error("the motion has fewer than 3 frames");
  stimulus::FlightOptions fo;
  fo.clearance = th.flight_clearance;
  MetricResult r;
  const std::vector<glm::dvec3> joints = stimulus::joint_positions(m);  // one pass of kinematics for the flight and the centre of mass
  r.flight = stimulus::detect_flights(stimulus::lowest_joint_heights(joints, m.skeleton.joints.size()), m.frame_time, fo).main();
  const int T = r.flight.start_frame, L = r.flight.end_frame;
  const double dt = m.frame_time;
  const int w = static_cast<int>(std::lround(th.window / dt));
  if (T < 1 || L + 1 >= m.frames) throw std::runtime_error("the flight touches the clip's first or last frame");
  if (L - T < w) throw std::runtime_error("the flight is shorter than one metric window");
  const auto com = centre_of_mass_path(m.skeleton, joints);
  const glm::dvec3 dir = stimulus::fit_ballistic(com, T, L, dt).direction();
  // Central differences, at takeoff and landing too (the 7 cm rule's first and last flight
  // frames lie inside the airborne phase, so their neighbours are airborne as well).
  const auto velocity = [&](int f) { return (com[f + 1] - com[f - 1]) / (2 * dt); };
  for (int f = T; f <= L; ++f) {
    const glm::dvec3 v = velocity(f);
    r.time.push_back((f - T) * dt);
    r.horizontal_velocity.push_back(glm::dot(v, dir));
    r.vertical_velocity.push_back(v.y);
  }
  r.g_eff = (r.vertical_velocity.back() - r.vertical_velocity.front()) / ((L - T) * dt);
  r.gravity_pass = r.g_eff > th.g_eff_lower && r.g_eff < th.g_eff_upper;
  r.pass = r.gravity_pass;
  r.h_err_min = r.v_err_min = INFINITY;
  r.h_err_max = r.v_err_max = r.composite_max = -INFINITY;
  for (int i = 0; i + w <= L - T; ++i) {
    MetricWindow win;
    win.start = i * dt;
    win.h_err = r.horizontal_velocity[i + w] - r.horizontal_velocity[i];
    win.v_err = r.vertical_velocity[i + w] - r.vertical_velocity[i] - th.gravity * w * dt;
    win.composite = composite_error(win.h_err, win.v_err, th);
    win.fails = !(win.h_err > th.h_err_lower && win.h_err < th.h_err_upper && win.v_err > th.v_err_lower &&
                  win.v_err < th.v_err_upper && win.composite < 1.0);
    r.pass = r.pass && !win.fails;
    r.h_err_min = std::min(r.h_err_min, win.h_err);
    r.h_err_max = std::max(r.h_err_max, win.h_err);
    r.v_err_min = std::min(r.v_err_min, win.v_err);
    r.v_err_max = std::max(r.v_err_max, win.v_err);
    r.composite_max = std::max(r.composite_max, win.composite);
    r.windows.push_back(win);
  }
  return r;
}

}  // namespace ballistic::analysis
