#include "ballistic/stimulus/motion.h"

#include "ballistic/core/hash.h"

namespace ballistic::stimulus {

std::string_view channel_name(Channel c) {
  switch (c) {
    case Channel::Xposition: return "Xposition";
    case Channel::Yposition: return "Yposition";
    case Channel::Zposition: return "Zposition";
    case Channel::Xrotation: return "Xrotation";
    case Channel::Yrotation: return "Yrotation";
    case Channel::Zrotation: return "Zrotation";
  }
  return "?";
}

int Skeleton::find(std::string_view name) const {
  for (std::size_t i = 0; i < joints.size(); ++i)
    if (joints[i].name == name) return static_cast<int>(i);
  return -1;
}

std::array<int, 3> Skeleton::root_position_columns() const {
  std::array<int, 3> columns{-1, -1, -1};
  if (joints.empty()) return columns;
  const Joint& root = joints.front();
  for (std::size_t k = 0; k < root.channels.size(); ++k)
    if (!is_rotation(root.channels[k]))
      columns[channel_axis(root.channels[k])] = root.first_channel + static_cast<int>(k);
  return columns;
}

std::uint64_t motion_hash(const Motion& m) {
  std::uint64_t h = core::kFnv1a64OffsetBasis;
  const auto add = [&h](const void* data, std::size_t bytes) {
    h = core::fnv1a64(std::string_view(static_cast<const char*>(data), bytes), h);
  };
  add(&m.frame_time, sizeof m.frame_time);
  add(&m.frames, sizeof m.frames);
  for (const Joint& j : m.skeleton.joints) {
    add(&j.offset, sizeof j.offset);
    add(&j.parent, sizeof j.parent);
    add(j.channels.data(), j.channels.size() * sizeof(Channel));
  }
  add(m.values.data(), m.values.size() * sizeof(double));
  return h;
}

}  // namespace ballistic::stimulus
