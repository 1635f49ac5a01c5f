// The ballistic error metric of the paper's section 5 (equations 2-8), on any motion.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "ballistic/core/constants.h"
#include "ballistic/stimulus/flight.h"
#include "ballistic/stimulus/motion.h"

namespace ballistic::analysis {

// Constants of the metric; paper() has the published ones (metric_constants.tsv).
struct MetricThresholds {
  double window = 0.1;      // s, eq. 4 and 6
  double gravity = core::kGravity;    // m/s^2, expected in eq. 6
  double h_err_lower = -0.13, h_err_upper = 0.10;  // m/s, eq. 5
  double v_err_lower = -0.32, v_err_upper = 0.22;  // m/s, eq. 7
  double g_eff_lower = -12.7, g_eff_upper = -9.0;  // m/s^2, eq. 3
  double flight_clearance = 0.07;                  // m, the appendix's flight rule
  static MetricThresholds paper() { return {}; }
  // Reads "name<TAB>value[...]" rows with a header line (the layout of metric_constants.tsv):
  // names given override the paper's values, others keep them. Unknown names, bad numbers and
  // inconsistent bounds throw std::invalid_argument naming the source and line.
  static MetricThresholds parse_tsv(std::string_view text, std::string_view source_name);
};

// Eq. 8: the squared distance of a velocity error (h_err, v_err, m/s) in units of the thresholds
// on its side (h_err_upper for a horizontal acceleration, -h_err_lower for a deceleration, and so
// on); below 1, the metric calls the combination unnoticed.
double composite_error(double h_err, double v_err, const MetricThresholds& thresholds = MetricThresholds::paper());

struct MetricWindow {
  double start = 0;       // s since the flight's first frame
  double h_err = 0;       // eq. 4, m/s
  double v_err = 0;       // eq. 6, m/s
  double composite = 0;   // eq. 8, denominators by the sign of each component
  bool fails = false;
};

struct MetricResult {
  double g_eff = 0;       // eq. 2, m/s^2, from the centre of mass
  bool gravity_pass = false;
  double h_err_min = 0, h_err_max = 0, v_err_min = 0, v_err_max = 0, composite_max = 0;
  bool pass = false;      // gravity, every window's components and composite all within bounds
  std::vector<MetricWindow> windows;
  stimulus::FlightPhase flight;
  // Centre-of-mass velocities over the flight (for plots): time since the flight's first frame
  // (s), along the jump (m/s), and up (m/s).
  std::vector<double> time, horizontal_velocity, vertical_velocity;
};

// Evaluates the motion's flight phase. Throws std::runtime_error when there is no flight or it
// is shorter than one window.
MetricResult evaluate_metric(const stimulus::Motion& motion, const MetricThresholds& thresholds = MetricThresholds::paper());

}  // namespace ballistic::analysis
