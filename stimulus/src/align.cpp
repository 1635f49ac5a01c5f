#include "ballistic/stimulus/align.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "ballistic/stimulus/kinematics.h"

namespace ballistic::stimulus {

glm::dmat3 Alignment::rotation() const { return axis_rotation(1, yaw_degrees); }

Alignment alignment_for(const Motion& m, double ground, const glm::dvec3& dir) {
  const auto cols = m.skeleton.root_position_columns();
  if (cols[0] < 0 || cols[1] < 0 || cols[2] < 0)
    throw std::invalid_argument("align: the root has no position channels");
  const auto first = m.frame(0);
  Alignment a;
  a.translation = {-first[cols[0]], -ground, -first[cols[2]]};
  // A rotation about +Y by yaw maps (cos yaw, 0, sin yaw) onto +X.
  a.yaw_degrees = std::atan2(dir.z, dir.x) * 180.0 / std::numbers::pi;
  return a;
}

glm::dvec3 euler_degrees(const glm::dmat3& r, const Channel order[3]) {
  const int i = channel_axis(order[0]), j = channel_axis(order[1]), k = channel_axis(order[2]);
  if (i == j || j == k || i == k) throw std::invalid_argument("euler_degrees: the three axes must differ");
  const double s = ((j - i + 3) % 3 == 1) ? 1.0 : -1.0;  // +1 for cyclic orders such as XYZ, ZXY
  const auto at = [&](int row, int col) { return r[col][row]; };
  const double sb = std::clamp(s * at(i, k), -1.0, 1.0);
  const double b = std::asin(sb);
  double a, c;
  if (std::abs(sb) < 1.0 - 1e-12) {
    a = std::atan2(-s * at(j, k), at(k, k));
    c = std::atan2(-s * at(i, j), at(i, i));
  } else {  // gimbal lock: put the whole remaining rotation in the first angle
    c = 0.0;
    a = std::atan2(s * at(k, j), at(j, j));
  }
  const double deg = 180.0 / std::numbers::pi;
  return {a * deg, b * deg, c * deg};
}

Motion align(const Motion& m, const Alignment& al) {
  const auto cols = m.skeleton.root_position_columns();
  if (cols[0] < 0 || cols[1] < 0 || cols[2] < 0)
    throw std::invalid_argument("align: the root has no position channels");
  const Joint& root = m.skeleton.joints.front();
  Channel order[3];
  int rot_cols[3];
  int n = 0;
  for (std::size_t k = 0; k < root.channels.size(); ++k)
    if (is_rotation(root.channels[k])) {
      if (n == 3) break;
      order[n] = root.channels[k];
      rot_cols[n++] = root.first_channel + static_cast<int>(k);
    }
  if (n != 3) throw std::invalid_argument("align: the root needs three rotation channels");
  const glm::dmat3 yaw = al.rotation();
  Motion out = m;
  for (int f = 0; f < m.frames; ++f) {
    auto row = out.frame(f);
    // The root offset is part of its translation: rotate offset + position, keep the offset.
    const glm::dvec3 p = glm::dvec3(row[cols[0]], row[cols[1]], row[cols[2]]) + root.offset;
    const glm::dvec3 q = yaw * (p + al.translation) - root.offset;
    row[cols[0]] = q.x; row[cols[1]] = q.y; row[cols[2]] = q.z;
    glm::dmat3 r(1.0);
    for (int a = 0; a < 3; ++a) r = r * axis_rotation(channel_axis(order[a]), row[rot_cols[a]]);
    const glm::dvec3 e = euler_degrees(yaw * r, order);
    for (int a = 0; a < 3; ++a) row[rot_cols[a]] = e[a];
  }
  return out;
}

}  // namespace ballistic::stimulus
