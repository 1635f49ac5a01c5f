#include "drawing.h"

#include <future>
#include <string>
#include <system_error>

#include "ballistic/experiment/commands.h"
#include "plugin.h"

namespace ballistic::experiment {
namespace {

const Drawing* load() {
  using Entry = const Drawing* (*)();
  const Drawing* d = reinterpret_cast<Entry>(plugin_entry("libballistic_drawing.so", "ballistic_drawing", "drawing"))();
  if (d->abi != kDrawingAbi)
    throw CommandError("libballistic_drawing.so is from another build (drawing interface " + std::to_string(d->abi) + ", this program needs " +
                       std::to_string(kDrawingAbi) + ")");
  return d;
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
