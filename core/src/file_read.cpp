#include "ballistic/core/file_read.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace ballistic::core {
namespace {

[[noreturn]] void fail(const std::filesystem::path& path, const std::string& why) { throw std::runtime_error(path.string() + ": " + why); }

// What a file that is not a regular one is, for messages.
std::string file_type_name(mode_t mode) {
  if (S_ISDIR(mode)) return "a folder";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode) || S_ISBLK(mode)) return "a device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

// Closes the descriptor on every way out.
struct Descriptor {
  int fd;
  ~Descriptor() { ::close(fd); }
};

}  // namespace

std::string byte_size_name(std::size_t bytes) {
  if (bytes >= (1u << 20) && bytes % (1u << 20) == 0) return std::to_string(bytes >> 20) + " MiB";
  if (bytes >= (1u << 10) && bytes % (1u << 10) == 0) return std::to_string(bytes >> 10) + " KiB";
  return std::to_string(bytes) + " bytes";
}

std::string read_regular_file(const std::filesystem::path& path, const FileLimits& limits) {
  // O_NONBLOCK: opening a FIFO must not wait for a writer; a regular file ignores it.
  const int flags = O_RDONLY | O_CLOEXEC | O_NONBLOCK | (limits.follow_links ? 0 : O_NOFOLLOW);
  const int fd = ::open(path.c_str(), flags);
  if (fd < 0) {
    if (errno == ENOENT) fail(path, "no such file");
    if (errno == ELOOP && !limits.follow_links) fail(path, "is a symbolic link, which " + std::string(limits.kind) + " may not be");
    fail(path, std::string("cannot be opened (") + std::strerror(errno) + ")");
  }
  const Descriptor closing{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) fail(path, std::string("cannot be read (") + std::strerror(errno) + ")");
  if (!S_ISREG(st.st_mode)) fail(path, "is " + file_type_name(st.st_mode) + ", not a regular file");
  const auto size = static_cast<std::size_t>(st.st_size);
  if (size > limits.max_bytes)
    fail(path, std::to_string(size) + " bytes, more than the " + byte_size_name(limits.max_bytes) + " " + std::string(limits.kind) + " may hold");
  std::string text(size, '\0');
  std::size_t done = 0;
  while (done < size) {
    const ssize_t n = ::read(fd, text.data() + done, size - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) fail(path, std::string("read error (") + std::strerror(errno) + ")");
    if (n == 0) break;  // cut shorter while read: what is there
    done += static_cast<std::size_t>(n);
  }
  text.resize(done);
  return text;
}

}  // namespace ballistic::core
