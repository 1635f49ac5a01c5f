// Alignment of a jump, as the paper's appendix: the root of the first frame at the horizontal
// origin, the ground at y = 0, and the jump direction turned onto +X.
#pragma once

#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>

#include "ballistic/stimulus/motion.h"

namespace ballistic::stimulus {

struct Alignment {
  glm::dvec3 translation{0.0};  // applied first, metres
  double yaw_degrees = 0.0;     // then a rotation about +Y
  glm::dmat3 rotation() const;
  glm::dvec3 apply(const glm::dvec3& p) const { return rotation() * (p + translation); }
};

// The alignment that puts `motion`'s first root position over the origin, `ground` at y = 0 and
// the horizontal direction `jump_direction` onto +X.
Alignment alignment_for(const Motion& motion, double ground, const glm::dvec3& jump_direction);

// Applies it to the root translation and orientation channels (re-expressed in the root's own
// rotation order). Throws std::invalid_argument if the root lacks position or rotation channels.
Motion align(const Motion& motion, const Alignment& alignment);

// Euler angles (degrees) of rotation `r` in the order of three distinct-axis rotation channels.
glm::dvec3 euler_degrees(const glm::dmat3& r, const Channel order[3]);

}  // namespace ballistic::stimulus
