// The OpenGL renderer: a checkered ground under a sky, a directional light whose shadow map puts
// the figure's shadow on the ground, the character or the sphere, multisample anti-aliasing,
// and motion blur over the exposure. Needs a current OpenGL 4.0 core context (in the browser,
// WebGL 2; see window.h); draws into its own framebuffers, so the same code serves the screen and
// offscreen capture. Nothing is allocated per frame once a track of the same shape has been drawn.
//
// Samples per pixel are max(msaa, blur_samples) (or what the OpenGL gives, if more); the
// blur_samples slices of the exposure (1, 2 or 4) share them out, each keeping samples /
// blur_samples of them for its edges, and each sample takes a part in proportion to the time of
// its slice it is covered for: a fast limb smears. Each part moves linearly through the
// exposure, from where it is at its start to where it is at its end. The constructor throws std::invalid_argument
// for a size, sample count or shadow size it cannot honour.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include <glm/mat4x4.hpp>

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
  // Blocks until the GL has finished the frames drawn so far.
  void finish() const;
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
  struct Region { int x = 0, y = 0, w = 0, h = 0; };  // GL pixels, origin bottom left

  struct Reach;  // where a frame's figure and its shadow can be
  // Poses at the exposure's start and end into the instance buffers, their bounding box, and the
  // screen rectangle that the figure and its shadow can reach.
  void fill_instances(const Track& track, double t);
  // How many balls (big, small) and limbs a pose has; the scratch buffers sized for them.
  void count_parts(const Track& track);
  // The parts at the exposure's start (k = 0) or end (k = 1), time t (s), into the instance data
  // and `reach`.
  void pose_at(const Track& track, int k, double t, Reach& reach);
  void upload_instances();
  // Draws sky and ground into regions `r` and `shadowed` of the multisampled scene (the
  // figure's shadow in `shadowed`) and, with `figure`, the figure into `r`.
  void draw_region(const Region& r, const Region& shadowed, bool figure, const glm::mat4& light_vp);
  // Copies (resolving samples) region r from one framebuffer to another.
  void copy(const Region& r, unsigned from_fbo, unsigned to_fbo) const;
  // The uniforms that stay as they are for this renderer's camera, light and mode.
  void set_fixed_uniforms() const;
  // The figure through the exposure, seen by the camera (each slice of the exposure into its
  // own samples) or (shadow pass: coverage only) by the light.
  void draw_figure(bool shadow_pass) const;

  std::unique_ptr<Gl> gl_;
  int width_, height_;
  SceneOptions options_;
  Camera camera_;
  glm::dmat4 view_{1.0}, projection_{1.0};  // the camera's, fixed
  int samples_ = 1;
  // Per-frame scratch, sized once per track shape.
  std::vector<glm::dvec3> pose_;
  std::vector<float> ball_data_, limb_data_;  // 4 and 8 floats a part, one run of parts per end of the exposure
  int big_balls_ = 0, small_balls_ = 0, limbs_ = 0;  // per pose
  glm::dvec3 bounds_lo_{0.0}, bounds_hi_{0.0};      // m, over the exposure
  Region body_reach_, shadow_reach_;  // where the figure can be, where its shadow can
  std::array<Region, 2> dirty_{};     // where the frame differs from the background
};

}  // namespace ballistic::display
