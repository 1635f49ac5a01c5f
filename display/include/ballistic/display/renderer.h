// The OpenGL renderer: ground with a checker texture, a directional light with a shadow map, the
// character or the sphere, multisampling, and motion blur by blending sub-frames. Needs a
// current OpenGL 3.3 core context (see window.h); draws into its own framebuffers, so the same
// code serves the screen and offscreen capture. Nothing is allocated per frame.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "ballistic/display/scene.h"

namespace ballistic::display {

class Renderer {
 public:
  Renderer(int width, int height, SceneOptions options = {}, Camera camera = {});
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Draws the track as it is at time t (s), motion blur included, into the frame buffer.
  void draw(const Track& track, double t);
  // Copies the last drawn frame to the window's back buffer.
  void blit_to_screen(int window_width, int window_height) const;
  // The last drawn frame as 8-bit RGB, top row first; `out` is resized to width * height * 3.
  void read_rgb(std::vector<std::uint8_t>& out) const;

  int width() const { return width_; }
  int height() const { return height_; }
  const Camera& camera() const { return camera_; }
  const SceneOptions& options() const { return options_; }

 private:
  struct Gl;
  std::unique_ptr<Gl> gl_;
  int width_, height_;
  SceneOptions options_;
  Camera camera_;
  std::vector<glm::dvec3> pose_;  // scratch for one sub-frame
};

}  // namespace ballistic::display
