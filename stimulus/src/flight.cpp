#include "ballistic/stimulus/flight.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "ballistic/stimulus/kinematics.h"

namespace ballistic::stimulus {

const FlightPhase& FlightDetection::main() const {
  if (flights.empty()) throw std::runtime_error("no flight phase: the lowest joint never rises more than the clearance above the ground");
  return *std::max_element(flights.begin(), flights.end(), [](const FlightPhase& a, const FlightPhase& b) {
    return a.end_frame - a.start_frame < b.end_frame - b.start_frame;
  });
}

FlightDetection detect_flights(std::span<const double> lowest, double frame_time, const FlightOptions& options) {
  FlightDetection d;
  if (lowest.empty()) return d;
  d.ground = options.ground ? *options.ground : *std::min_element(lowest.begin(), lowest.end());
  const double level = d.ground + options.clearance;
  const int n = static_cast<int>(lowest.size());
  for (int f = 0; f < n;) {
    if (lowest[f] > level) {
      int e = f + 1;
      while (e < n && lowest[e] > level) ++e;
      if (e < n && (e - f) * frame_time >= options.min_duration) d.flights.push_back({f, e});
      f = e;
    } else {
      ++f;
    }
  }
  return d;
}

FlightDetection detect_flights(const Motion& m, const FlightOptions& options) {
  const auto lowest = lowest_joint_heights(m);
  return detect_flights(lowest, m.frame_time, options);
}

}  // namespace ballistic::stimulus
