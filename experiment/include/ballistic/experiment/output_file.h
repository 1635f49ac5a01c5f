// Output files that appear whole or not at all.
#pragma once

#include <filesystem>
#include <string_view>

namespace ballistic::cli {

// Writes `contents` to a temporary file beside `path` and renames it into place; on any
// failure nothing is left behind and CommandError names the path.
void write_file_atomically(const std::filesystem::path& path, std::string_view contents);

}  // namespace ballistic::cli
