#include "plugin.h"

#include <dlfcn.h>

#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include "ballistic/experiment/commands.h"

namespace ballistic::experiment {
namespace {

std::vector<std::filesystem::path> candidates(const char* library) {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return {library};
  const std::filesystem::path dir = exe.parent_path();
  return {dir / library, dir / ".." / "lib" / "ballistic" / library};
}

}  // namespace

void* plugin_entry(const char* library, const char* symbol, const char* user) {
  std::string tried, why;
  for (const std::filesystem::path& path : candidates(library)) {
    tried += (tried.empty() ? "" : ", ") + path.string();
    if (!std::filesystem::exists(path)) continue;
    void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);  // never closed: its code stays in use
    if (!handle) {
      why = ::dlerror();
      continue;
    }
    if (void* entry = ::dlsym(handle, symbol)) return entry;
    why = path.string() + " has no entry point " + symbol;
  }
  throw CommandError(std::string(user) + " needs " + library + " (looked in " + tried + ")" + (why.empty() ? "" : ": " + why));
}

}  // namespace ballistic::experiment
