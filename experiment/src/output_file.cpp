#include "ballistic/experiment/output_file.h"

#include <fstream>
#include <system_error>
#include <unistd.h>

#include "ballistic/experiment/commands.h"

namespace ballistic::cli {

void write_file_atomically(const std::filesystem::path& path, std::string_view contents) {
  std::filesystem::path tmp = path;
  tmp += ".tmp-" + std::to_string(::getpid());
  std::error_code ec;
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw CommandError(path.string() + ": cannot be written");
    out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
    out.flush();
    if (!out) {
      std::filesystem::remove(tmp, ec);
      throw CommandError(path.string() + ": write failed");
    }
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw CommandError(path.string() + ": cannot be written (" + ec.message() + ")");
  }
}

}  // namespace ballistic::cli
