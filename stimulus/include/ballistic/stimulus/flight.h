// Flight-phase detection, as the paper's appendix defines it.
#pragma once

#include <optional>
#include <span>
#include <vector>

#include "ballistic/stimulus/motion.h"

namespace ballistic::stimulus {

struct FlightOptions {
  double clearance = 0.07;   // metres above the ground the lowest joint must rise (paper: 7 cm)
  double min_duration = 0.1; // seconds; shorter airborne spells (a foot glitch) are not flights
  // Ground height in metres; unset: estimated as the clip's lowest joint height.
  std::optional<double> ground;
};

struct FlightPhase {
  int start_frame = 0;  // first frame whose lowest joint is more than `clearance` above ground
  int end_frame = 0;    // first later frame whose lowest joint is back within `clearance`
  double duration(double frame_time) const { return (end_frame - start_frame) * frame_time; }
};

struct FlightDetection {
  double ground = 0.0;              // ground height used, metres
  std::vector<FlightPhase> flights; // in time order; a flight still airborne at the clip's end is left out
  // The longest flight; throws std::runtime_error if none was found.
  const FlightPhase& main() const;
};

FlightDetection detect_flights(const Motion& motion, const FlightOptions& options = {});
FlightDetection detect_flights(std::span<const double> lowest_joint_heights, double frame_time,
                               const FlightOptions& options = {});

}  // namespace ballistic::stimulus
