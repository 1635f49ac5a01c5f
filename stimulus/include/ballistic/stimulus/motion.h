// Skeletons and motions as read from BVH, in SI units.
//
// A Motion is a skeleton plus a dense table of channel values: frame-major, one row of
// Skeleton::channel_count values per frame. Translation channels hold metres, rotation
// channels hold degrees, as in BVH. Y is up.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <glm/vec3.hpp>

namespace ballistic::stimulus {

// Metres per BVH unit in CMU's cgspeed conversions (ASF `length 0.45`: 1 unit = 1/0.45 inch).
inline constexpr double kCmuMetresPerUnit = 0.0254 / 0.45;

enum class Channel : std::uint8_t { Xposition, Yposition, Zposition, Xrotation, Yrotation, Zrotation };

// "Xposition" and so on; the names BVH uses.
std::string_view channel_name(Channel c);
constexpr bool is_rotation(Channel c) { return c >= Channel::Xrotation; }
// 0, 1, 2 for the X, Y, Z axis of a channel.
constexpr int channel_axis(Channel c) { return static_cast<int>(c) % 3; }

struct Joint {
  std::string name;              // End Sites are named "<parent>/End"
  int parent = -1;               // index into Skeleton::joints; -1 for the root
  glm::dvec3 offset{0.0};        // from the parent joint, metres
  std::vector<Channel> channels; // in file order; empty for an End Site
  int first_channel = 0;         // column of channels[0] in a frame row
  bool end_site = false;
};

struct Skeleton {
  std::vector<Joint> joints;     // file order: every parent comes before its children
  int channel_count = 0;

  // Index of the joint called `name`, or -1.
  int find(std::string_view name) const;
  // Columns of the root's Xposition, Yposition, Zposition channels; -1 where absent.
  std::array<int, 3> root_position_columns() const;
};

struct Motion {
  Skeleton skeleton;
  double frame_time = 1.0 / 120.0;  // seconds between frames
  int frames = 0;
  std::vector<double> values;       // frames * skeleton.channel_count
  // Scale of the file the motion came from; format_bvh converts back with it.
  double metres_per_unit = kCmuMetresPerUnit;

  double fps() const { return 1.0 / frame_time; }
  std::span<double> frame(int f) {
    return {values.data() + static_cast<std::size_t>(f) * skeleton.channel_count,
            static_cast<std::size_t>(skeleton.channel_count)};
  }
  std::span<const double> frame(int f) const {
    return {values.data() + static_cast<std::size_t>(f) * skeleton.channel_count,
            static_cast<std::size_t>(skeleton.channel_count)};
  }
};

// FNV-1a 64 of what a motion shows: its frame time, skeleton offsets and channel layout, and every
// channel value, as their bytes. Two motions with one hash are the same motion to the program.
std::uint64_t motion_hash(const Motion& motion);

}  // namespace ballistic::stimulus
