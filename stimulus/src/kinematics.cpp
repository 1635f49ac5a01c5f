#include "ballistic/stimulus/kinematics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace ballistic::stimulus {

glm::dmat3 axis_rotation(int axis, double degrees) {
  const double a = degrees * std::numbers::pi / 180.0;
  const double c = std::cos(a), s = std::sin(a);
  glm::dmat3 r(1.0);  // glm is column-major: r[col][row]
  const int i = (axis + 1) % 3, j = (axis + 2) % 3;
  r[i][i] = c; r[j][i] = -s;
  r[i][j] = s; r[j][j] = c;
  return r;
}

void forward_kinematics(const Skeleton& sk, std::span<const double> frame, std::span<glm::dvec3> out,
                        std::span<glm::dmat3> rotations) {
  const std::size_t n = sk.joints.size();
  if (out.size() != n || (!rotations.empty() && rotations.size() != n))
    throw std::invalid_argument("forward_kinematics: output size does not match the skeleton");
  // World rotations are needed for every parent; keep them on the stack for typical skeletons.
  constexpr std::size_t kStack = 128;
  glm::dmat3 stack_rot[kStack];
  std::vector<glm::dmat3> heap_rot;
  glm::dmat3* world = stack_rot;
  if (!rotations.empty()) world = rotations.data();
  else if (n > kStack) { heap_rot.resize(n); world = heap_rot.data(); }

  for (std::size_t i = 0; i < n; ++i) {
    const Joint& j = sk.joints[i];
    glm::dvec3 t = j.offset;
    glm::dmat3 r(1.0);
    for (std::size_t k = 0; k < j.channels.size(); ++k) {
      const double v = frame[j.first_channel + k];
      const Channel c = j.channels[k];
      if (!is_rotation(c)) t[channel_axis(c)] += v;
      else if (v != 0.0) r = r * axis_rotation(channel_axis(c), v);  // 0 degrees is the identity (most of the built-ins' angles)
    }
    if (j.parent < 0) {
      out[i] = t;
      world[i] = r;
    } else {
      out[i] = out[j.parent] + world[j.parent] * t;
      world[i] = world[j.parent] * r;
    }
  }
}

std::vector<glm::dvec3> joint_positions(const Motion& m) {
  const std::size_t n = m.skeleton.joints.size();
  std::vector<glm::dvec3> all(n * m.frames);
  for (int f = 0; f < m.frames; ++f)
    forward_kinematics(m.skeleton, m.frame(f), std::span(all).subspan(f * n, n));
  return all;
}

std::vector<double> lowest_joint_heights(std::span<const glm::dvec3> positions, std::size_t joints) {
  if (joints == 0 || positions.size() % joints != 0)
    throw std::invalid_argument("lowest_joint_heights: the positions are not whole frames of the skeleton");
  std::vector<double> lowest(positions.size() / joints);
  for (std::size_t f = 0; f < lowest.size(); ++f) {
    double y = std::numeric_limits<double>::infinity();
    for (const auto& p : positions.subspan(f * joints, joints)) y = std::min(y, p.y);
    lowest[f] = y;
  }
  return lowest;
}

std::vector<double> lowest_joint_heights(const Motion& m) { return lowest_joint_heights(joint_positions(m), m.skeleton.joints.size()); }

}  // namespace ballistic::stimulus
