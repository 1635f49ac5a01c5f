// Files that appear whole or not at all: written beside their place, flushed to the disk, and
// renamed into it. A reader sees the old file or the new one, never a part.
#pragma once

#include <filesystem>
#include <functional>
#include <string_view>

namespace ballistic::core {

// Writes `contents` to `path`. Throws std::runtime_error naming the path; on any failure the
// old file (if any) is untouched and no temporary is left behind.
void write_file_atomically(const std::filesystem::path& path, std::string_view contents);

// The same for a writer that makes the file itself (an image library, say): `write` is given a
// temporary path with the same extension as `path` and must create it or throw.
void replace_file_atomically(const std::filesystem::path& path,
                             const std::function<void(const std::filesystem::path& temporary)>& write);

}  // namespace ballistic::core
