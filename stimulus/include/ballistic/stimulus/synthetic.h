// Built-in synthetic standing broad jumps, so the program runs without any capture data.
//
// Each jump is made on a CMU-like skeleton (same joint names and channel layout as CMU's BVH
// conversions): stand, crouch with arms swinging back, push-off, flight, landing absorption,
// recovery. In flight the de Leva centre of mass follows an exact parabola under `gravity`; in
// stance the toes stay planted; joint angles and the root are continuous with continuous
// velocity throughout, and the takeoff velocity is exactly the one asked for.
#pragma once

#include <span>

#include "ballistic/core/constants.h"
#include "ballistic/stimulus/motion.h"

namespace ballistic::stimulus {

struct SyntheticJumpParams {
  double takeoff_horizontal = 1.5;  // centre-of-mass velocity at toe-off, m/s, along +Z (as CMU)
  double takeoff_vertical = 2.0;    // m/s, up
  double gravity = core::kGravity;            // m/s^2
  double crouch_depth = 1.0;        // 1 = a typical crouch; scales knee and hip bend
  double arm_swing = 1.0;           // 1 = a typical arm swing
  double frame_rate = 120.0;        // Hz
};

// The 7 built-in variants, differing in distance and height; their mean takeoff velocity is
// 1.5 m/s horizontal and 2.0 m/s vertical, as in the paper's source jumps.
std::span<const SyntheticJumpParams> builtin_jump_params();

// Thrown for parameters outside what the generator can make (std::invalid_argument).
Motion synthetic_jump(const SyntheticJumpParams& params);

// Built-in jump `index`, 1 to 7 (written by `ballistic synth` as jump01.bvh ... jump07.bvh).
Motion builtin_jump(int index);

// Time (s) from the first frame to toe-off and to touch-down of a synthetic jump: the true
// contact events, a few frames outside the 7 cm flight rule.
struct SyntheticTiming { double takeoff, landing; };
SyntheticTiming synthetic_timing(const SyntheticJumpParams& params);

}  // namespace ballistic::stimulus
