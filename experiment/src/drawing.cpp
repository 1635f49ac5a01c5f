#include "drawing.h"

#include <dlfcn.h>

#include <future>
#include <string>
#include <system_error>

#include "ballistic/experiment/commands.h"

namespace ballistic::experiment {
namespace {

const char* const kLibrary = "libballistic_drawing.so";

// Beside the program (the build tree), then in ../lib/ballistic/ from it (an install).
std::vector<std::filesystem::path> candidates() {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return {kLibrary};
  const std::filesystem::path dir = exe.parent_path();
  return {dir / kLibrary, dir / ".." / "lib" / "ballistic" / kLibrary};
}

const Drawing* load() {
  std::string tried, why;
  for (const std::filesystem::path& path : candidates()) {
    tried += (tried.empty() ? "" : ", ") + path.string();
    if (!std::filesystem::exists(path)) continue;
    void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);  // never closed: its code stays in use
    if (!handle) {
      why = ::dlerror();
      continue;
    }
    using Entry = const Drawing* (*)();
    const auto entry = reinterpret_cast<Entry>(::dlsym(handle, "ballistic_drawing"));
    if (!entry) {
      why = path.string() + " has no entry point ballistic_drawing";
      continue;
    }
    const Drawing* d = entry();
    if (d->abi != kDrawingAbi) {
      why = path.string() + " is from another build (drawing interface " + std::to_string(d->abi) + ", this program needs " +
            std::to_string(kDrawingAbi) + ")";
      continue;
    }
    return d;
  }
  throw CommandError("drawing needs " + std::string(kLibrary) + " (looked in " + tried + ")" + (why.empty() ? "" : ": " + why));
}

// The one load, begun by whichever of a DrawingPreload and drawing() comes first.
const std::shared_future<const Drawing*>& loading() {
  static const std::shared_future<const Drawing*> loaded = std::async(std::launch::async, load).share();
  return loaded;
}

}  // namespace

DrawingPreload::DrawingPreload() { (void)loading(); }

DrawingPreload::~DrawingPreload() { loading().wait(); }

const Drawing& drawing() { return *loading().get(); }

}  // namespace ballistic::experiment
