// The sphere stimulus: a ball on the centre-of-mass path of a motion's flight, for
// human-vs-sphere studies, that moves as a real ball would before and after it.
#pragma once

#include <span>
#include <vector>

#include <glm/vec3.hpp>

#include "ballistic/stimulus/centre_of_mass.h"
#include "ballistic/stimulus/flight.h"
#include "ballistic/stimulus/motion.h"

namespace ballistic::stimulus {

// How a ball leaves the ground and comes back to it; SI units.
struct SphereOptions {
  double radius = 0.12;           // m: the ball rests with its centre this far above the ground
  double rolling_decel = 1.5;     // m/s^2: how fast it slows to rest once it has landed
};

// The ball's centre, frame for frame, for a centre-of-mass path `com` (metres, one point per
// frame, frame_time s apart) whose flight is `flight`, over a ground at height `ground` (m).
// Within the flight it is the centre of mass exactly. Before it, the ball rests on the ground
// where the flight's parabola, traced back, leaves the ground, and is launched along that
// parabola (a ball thrown up from the floor); after the flight it follows its parabola on down
// to the ground, where the fall stops dead and it rolls on, slowing to rest. The parabolas use
// the flight's own fitted gravity and the velocities of its first and last tenth of a second,
// so a flight with an error leaves and lands as it flies. Human and sphere stimuli of one
// motion therefore have the same frames and the same flight.
std::vector<glm::dvec3> sphere_path(std::span<const glm::dvec3> com, const FlightPhase& flight, double frame_time,
                                    double ground, const SphereOptions& options = {});

// A one-joint motion ("Sphere", channels Xposition Yposition Zposition) whose root follows
// sphere_path of `motion` (its main flight and ground as detect_flights finds them), frame for
// frame, at the same rate. It is valid BVH. Throws std::runtime_error for a motion without a flight.
Motion sphere_motion(const Motion& motion, const SphereOptions& options = {}, ComModel model = ComModel::DeLeva1996);

}  // namespace ballistic::stimulus
