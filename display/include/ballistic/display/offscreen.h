// Offscreen capture: any motion rendered to PNG through OpenImageIO, one frame or a contact
// sheet of evenly spaced frames. Needs a display (headless: under xvfb-run -a).
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include "ballistic/display/scene.h"
#include "ballistic/display/window.h"

namespace ballistic::display {

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  // top row first
};

// A hidden window whose context renders any number of images.
class Offscreen {
 public:
  Offscreen();  // throws DisplayError without a display
  // The track at time t (s).
  Image render(const Track& track, double t, int width, int height, const SceneOptions& options = {});
  // N evenly spaced frames from first to last, tiled into one width x height image.
  Image contact_sheet(const Track& track, int count, int width, int height, const SceneOptions& options = {});
  // Makes its context current, for drawing with a Renderer of one's own (render and
  // contact_sheet do it themselves).
  void make_current() { window_.make_current(); }

 private:
  Window window_;
};
// Writes atomically; throws std::runtime_error naming the path.
void write_png(const Image& image, const std::filesystem::path& path);

}  // namespace ballistic::display
