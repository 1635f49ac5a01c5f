// Files read whole, with limits: only a regular file (never a FIFO, a device or a folder, which
// could hang the reader or never end), of at most the bytes its kind may hold, and with
// `follow_links = false` never through a symbolic link.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>

namespace ballistic::core {

struct FileLimits {
  std::size_t max_bytes = 0;  // a larger file is refused before any of it is read
  std::string_view kind;      // what the file is, for messages: "a BVH file", "a session log"
  bool follow_links = true;   // false: a symbolic link is refused (the files of a session folder)
};

// The whole file. Throws std::runtime_error "PATH: why" for a missing file, one that is not a
// regular file, a refused link, one larger than the limit ("PATH: 1073741824 bytes, more than the
// 64 MiB a BVH file may hold"), or a read error.
std::string read_regular_file(const std::filesystem::path& path, const FileLimits& limits);

// "64 MiB", "512 KiB", "300 bytes".
std::string byte_size_name(std::size_t bytes);

}  // namespace ballistic::core
