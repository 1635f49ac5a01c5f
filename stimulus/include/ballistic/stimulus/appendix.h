// The error-generation routines of Reitsma & Pollard (2003), Appendix, one function each.
//
// They work on the root translation of one flight, given as a span of positions (metres) whose
// index 0 is the flight's first frame. None of them allocates; scratch arrays come from the caller.
#pragma once

#include <span>

#include <glm/vec3.hpp>

#include "ballistic/stimulus/motion.h"
#include "ballistic/stimulus/source_jump.h"

namespace ballistic::stimulus {

// The ease curve of Rampin, s(x) = -2x^3 + 3x^2 on [0, 1].
constexpr double smoothstep(double x) { return x * x * (3.0 - 2.0 * x); }

// Rampin(E, U, a, b): U[i] = 0 before frame a, E * s((i - a) / (b - a)) from a to b, E after b.
void rampin(double magnitude, int a, int b, std::span<double> u);

// GetPosition(U, V): integrates a velocity error U (m/s per frame) into a position change V
// (metres) by the trapezoidal rule, V[0] = 0.
void get_position(std::span<const double> u, double frame_time, std::span<double> v);

// AddError(E, D, M, a, b): ramps a velocity error of E m/s along unit direction D in from frame
// a to frame b and adds the resulting position change to `root` (it persists after b).
// `u` and `v` are scratch arrays at least root.size() long.
void add_error(double magnitude, const glm::dvec3& direction, int a, int b, double frame_time,
               std::span<glm::dvec3> root, std::span<double> u, std::span<double> v);

// Duration(M, G, E): flight time (s) of a jump with takeoff vertical velocity V_i (m/s), gravity
// G (m/s^2, negative), and vertical velocity error E ramped in from 0.1 s to 0.2 s, landing dy
// metres above its takeoff height: the positive root of G/2 t^2 + (V_i + E) t - 0.15 E - dy = 0.
// Throws std::domain_error if the jump never comes back down to dy.
double duration(double takeoff_vertical_velocity, double gravity, double vertical_error, double dy);

// Timewarp(M, N, t_m, t_n): writes rows flight.start_frame .. out.frames-1 of `out` (sized by
// the caller) from `source`, whose flight [flight.start_frame, flight.end_frame] lasts t_m, so
// that the flight lasts `new_duration` (t_n, seconds; the landing may fall between frames).
// The time map eases in and out, keeping joint velocities continuous at takeoff and landing; the
// first `hold_frames` frames keep their timing (a vertical error holds its 0.2 s ramp window so
// the ramp sits on unwarped motion). The root's ballistic part (the fit's mean horizontal
// velocity; V_i and fit.gravity vertically) is removed before the warp and added back with
// `new_gravity` over the new duration. After landing the source's frames follow, at the same
// phase of their own landing, moved by where the new ballistic flight lands relative to the old.
void timewarp(const Motion& source, const FlightPhase& flight, const BallisticFit& fit,
              double new_duration, double new_gravity, Motion& out, int hold_frames = 0);

// Deseam(M, dY, dV): adds to the root heights of frames at times t = i * frame_time within
// [t_a, t_b] the cubic D with D(t_a) = D'(t_a) = 0, D(t_b) = dy (m) and D'(t_b) = dv (m/s):
// (-2dY + w dV) x^3 + (3dY - w dV) x^2 with x = (t - t_a) / w over the window's true length
// w = t_b - t_a seconds. The appendix prints 0.1 for w, which gives the end velocity dV only for
// a 0.1 s window; its window runs from 0.2 s after takeoff to landing, so w is used instead.
void deseam(double dy, double dv, double t_a, double t_b, double frame_time, std::span<glm::dvec3> root);

// Deseam mirrored into the first `window` seconds after landing (Deseam::AfterLanding): the
// flight stays exactly ballistic, and the root after it starts `dy` metres and `dv` m/s above the
// source's (where the flight left off) and rejoins the source's path, position and velocity, by
// the window's end: C(tau) = D(1 - tau / window) with dY = dy and dV = -dv. `root[i]` is at
// time i * frame_time after the landing frame (root[0], the landing frame itself, is unchanged).
void deseam_after_landing(double dy, double dv, double window, double frame_time, std::span<glm::dvec3> root);

}  // namespace ballistic::stimulus
