// Reading and writing BVH (Biovision Hierarchy) motion files.
//
// Lengths are converted to metres on load (BvhReadOptions::metres_per_unit) and back on write
// (Motion::metres_per_unit). Every parse problem throws BvhError whose message reads
// "FILE:LINE: problem", one line, ready to show a user.
#pragma once

#include <cstddef>

#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

#include "ballistic/stimulus/motion.h"

namespace ballistic::stimulus {

class BvhError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct BvhReadOptions {
  // Metres per file unit. Default: CMU's cgspeed conversions (1/0.45 inch = 0.0564444 m).
  // Use 0.01 for files in centimetres, 1.0 for files in metres.
  double metres_per_unit = kCmuMetresPerUnit;
};

// What a BVH file may hold: 64 MiB of text, a Frame Time of at most 1 s, and 600 s of motion (a
// jump takes seconds; a file beyond these is refused by name before it can fill the memory).
constexpr std::size_t kMaxBvhBytes = std::size_t{64} << 20;
constexpr double kMaxFrameTime = 1.0, kMaxBvhSeconds = 600.0;

// Parses BVH text. `source_name` names the input in error messages.
Motion parse_bvh(std::string_view text, std::string_view source_name, const BvhReadOptions& options = {});
// Reads a BVH file; a missing or unreadable file, one that is not a regular file (a FIFO, a
// device) and one larger than kMaxBvhBytes are BvhErrors too.
Motion read_bvh(const std::filesystem::path& path, const BvhReadOptions& options = {});

// BVH text of a motion with its skeleton and channel layout, lengths in Motion::metres_per_unit.
// Numbers are written in shortest round-trip form, so format then parse is lossless.
std::string format_bvh(const Motion& motion);

}  // namespace ballistic::stimulus
