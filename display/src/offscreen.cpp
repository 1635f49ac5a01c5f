#include "ballistic/display/offscreen.h"

#include <cmath>
#include <stdexcept>
#include <string_view>
#include <vector>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imagebuf.h>

#include "ballistic/core/atomic_file.h"

#include "ballistic/display/renderer.h"
#include "ballistic/display/window.h"

namespace ballistic::display {

namespace {
WindowOptions hidden() {
  WindowOptions wo;
  wo.width = 64;
  wo.height = 64;
  wo.visible = false;
  return wo;
}
}  // namespace

Offscreen::Offscreen() : window_(hidden()) {}

Image Offscreen::render(const Track& track, double t, int width, int height, const SceneOptions& options) {
  make_current();
  Renderer r(width, height, options);
  r.draw(track, t);
  Image img{width, height, {}};
  r.read_rgb(img.rgb);
  return img;
}

Image Offscreen::contact_sheet(const Track& track, int count, int width, int height, const SceneOptions& options) {
  if (count < 1 || count > 400) throw std::invalid_argument("contact sheet: 1 to 400 frames");
  make_current();
  const int cols = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(count))));
  const int rows = (count + cols - 1) / cols;
  const int tw = width / cols, th = height / rows;
  if (tw < 16 || th < 16) throw std::invalid_argument("contact sheet: tiles would be smaller than 16 pixels");
  Renderer r(tw, th, options);
  Image sheet{width, height, std::vector<std::uint8_t>(static_cast<std::size_t>(width) * height * 3, 255)};
  std::vector<std::uint8_t> tile;
  for (int i = 0; i < count; ++i) {
    const double t = count == 1 ? 0.0 : track.duration() * i / (count - 1);
    r.draw(track, t);
    r.read_rgb(tile);
    const int ox = (i % cols) * tw, oy = (i / cols) * th;
    for (int y = 0; y < th; ++y)
      std::copy_n(tile.begin() + static_cast<std::size_t>(y) * tw * 3, tw * 3,
                  sheet.rgb.begin() + (static_cast<std::size_t>(oy + y) * width + ox) * 3);
  }
  return sheet;
}

void write_png(const Image& image, const std::filesystem::path& path) {
  OIIO::ImageBuf buf(OIIO::ImageSpec(image.width, image.height, 3, OIIO::TypeDesc::UINT8), const_cast<std::uint8_t*>(image.rgb.data()));
  // Encoded in memory, then written by the atomic writer, which checks every write (an image
  // library's own file writes can miss a full disk and leave a truncated PNG).
  std::vector<unsigned char> png;
  OIIO::Filesystem::IOVecOutput memory(png);
  buf.set_write_ioproxy(&memory);
  if (!buf.write(path.string())) throw std::runtime_error(path.string() + ": cannot be encoded (" + buf.geterror() + ")");
  core::write_file_atomically(path, std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
}

}  // namespace ballistic::display
