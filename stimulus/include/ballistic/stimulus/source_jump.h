// A source jump prepared once for generating many stimuli: its flight phase and the ballistic
// fit of its centre of mass over that flight.
#pragma once

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "ballistic/stimulus/centre_of_mass.h"
#include "ballistic/stimulus/flight.h"
#include "ballistic/stimulus/motion.h"

namespace ballistic::stimulus {

// Least-squares ballistic fit of a trajectory over the flight, times from the flight's first
// frame: horizontal position linear in t, height quadratic in t.
struct BallisticFit {
  glm::dvec2 horizontal_velocity{0.0};  // (x, z), m/s
  double vertical_velocity = 0.0;       // at the flight's first frame, m/s (V_i)
  double gravity = 0.0;                 // m/s^2, negative downwards
  double rise = 0.0;                    // fitted height change from first to last flight frame, m
  double horizontal_speed() const;
  glm::dvec3 direction() const;         // unit horizontal jump direction (y = 0)
};

// Fits positions[first..last] sampled every `frame_time` seconds.
BallisticFit fit_ballistic(std::span<const glm::dvec3> positions, int first, int last, double frame_time);

struct SourceJumpOptions {
  FlightOptions flight;
  ComModel com = ComModel::DeLeva1996;
};

struct SourceJump {
  Motion motion;
  double ground = 0.0;      // metres
  FlightPhase flight;       // the main flight
  int flight_count = 0;     // flights detected in the clip
  BallisticFit com_fit;     // of the centre of mass: what the error routines preserve and change
  BallisticFit root_fit;    // of the root, for reports
};

// Detects the flight and fits it. Throws std::runtime_error when the root has no position
// channels, the clip has no flight phase, or the flight is too short for the 0.2 s error window.
SourceJump prepare_source(Motion motion, const SourceJumpOptions& options = {});

}  // namespace ballistic::stimulus
