#include "ballistic/core/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>
#include <system_error>

namespace ballistic::core {
namespace {

namespace fs = std::filesystem;

[[noreturn]] void fail(const fs::path& path, const std::string& why) {
  throw std::runtime_error(path.string() + ": cannot be written (" + why + ")");
}

// Beside the target, unique to this process, with the target's extension (image writers
// choose the format by it).
fs::path temporary_for(const fs::path& path) {
  fs::path tmp = path;
  tmp += ".tmp-" + std::to_string(::getpid()) + path.extension().string();
  return tmp;
}

// Flushes a written file to the disk, so that the rename never exposes an empty one.
void sync(const fs::path& file, const fs::path& target) {
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) fail(target, std::strerror(errno));
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  if (rc != 0) fail(target, std::string("fsync: ") + std::strerror(err));
}

// Renames a written, flushed temporary onto `path`; removes it if that fails.
void install(const fs::path& tmp, const fs::path& path) {
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    fail(path, ec.message());
  }
}

// Runs `write` on the temporary; on any failure removes it and rethrows.
template <class Write>
void write_temporary(const fs::path& tmp, Write&& write) {
  try {
    write();
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
}

}  // namespace

void replace_file_atomically(const fs::path& path, const std::function<void(const fs::path&)>& write) {
  const fs::path tmp = temporary_for(path);
  write_temporary(tmp, [&] {
    write(tmp);
    sync(tmp, path);  // another writer made it: reopen to flush it
  });
  install(tmp, path);
}

void write_file_atomically(const fs::path& path, std::string_view contents) {
  const fs::path tmp = temporary_for(path);
  write_temporary(tmp, [&] {
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_NOFOLLOW | O_CLOEXEC, 0644);  // never through a link
    if (fd < 0) fail(path, std::strerror(errno));
    std::size_t done = 0;
    while (done < contents.size()) {
      const ssize_t n = ::write(fd, contents.data() + done, contents.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) {
        const int err = errno;
        ::close(fd);
        fail(path, std::string("write failed: ") + std::strerror(err));
      }
      done += static_cast<std::size_t>(n);
    }
    const int synced = ::fsync(fd), err = errno;
    if (::close(fd) != 0 || synced != 0) fail(path, std::string("fsync: ") + std::strerror(synced != 0 ? err : errno));
  });
  install(tmp, path);
}

}  // namespace ballistic::core
