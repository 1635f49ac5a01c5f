// Forward kinematics: world joint positions from channel values.
//
// Convention (BVH, CMU): local = T(offset + translation channels) * R(c1) * R(c2) * R(c3) with
// the rotation channels composed in the order listed; world = parent_world * local.
#pragma once

#include <span>
#include <vector>

#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>

#include "ballistic/stimulus/motion.h"

namespace ballistic::stimulus {

// Rotation matrix of `degrees` about the X, Y or Z axis (right-handed).
glm::dmat3 axis_rotation(int axis, double degrees);

// World position (metres) of every joint for one frame. `out.size()` must equal
// skeleton.joints.size(); `rotations`, if not empty, receives each joint's world rotation.
void forward_kinematics(const Skeleton& skeleton, std::span<const double> frame,
                        std::span<glm::dvec3> out, std::span<glm::dmat3> rotations = {});

// World positions of every joint of every frame: frames * joints entries, frame-major.
std::vector<glm::dvec3> joint_positions(const Motion& motion);

// Height (metres) of the lowest joint or End Site in each frame.
std::vector<double> lowest_joint_heights(const Motion& motion);
// The same from joint_positions' output for a skeleton of `joints` joints (throws
// std::invalid_argument unless it holds whole frames).
std::vector<double> lowest_joint_heights(std::span<const glm::dvec3> positions, std::size_t joints);

}  // namespace ballistic::stimulus
