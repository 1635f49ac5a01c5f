// What the renderer shows: a jump, aligned as the paper shows every motion (starting at the
// same place and jumping the same way, +X), as a character or as a sphere on its centre-of-mass
// path, and how: camera, light, blur, anti-aliasing. No GL here.
#pragma once

#include <span>
#include <string>
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "ballistic/stimulus/motion.h"
#include "ballistic/stimulus/sphere.h"

namespace ballistic::display {

enum class Mode { Human, Sphere };

struct SceneOptions {
  Mode mode = Mode::Human;
  int blur_samples = 2;               // slices of the exposure sharing the samples: 1 (no blur), 2, 4
  double blur_span = 1.0 / 40.0;      // s: the exposure, ending at the frame's time
  int msaa = 4;                       // samples per pixel: 0 or 1 (none), 2, 4, 8, 16
  bool shadows = true;
  int shadow_size = 256;              // texels across the light's box round the figure (~2.5 m)
  glm::dvec3 light_direction{-0.35, -1.0, -0.45};  // towards the ground, from above and in front
  bool draw_figure = true;            // false: only ground and sky (for tests)
};

// The fixed camera of the paper's Figure 1: from the side and a little above, the jump
// crossing the view from left to right.
struct Camera {
  glm::dvec3 eye{0.75, 1.35, 4.2}, target{0.75, 0.65, 0.0};
  double fov_y_degrees = 40.0, near_plane = 0.1, far_plane = 400.0;
  glm::dmat4 view() const;
  glm::dmat4 projection(double aspect) const;
  // Pixel coordinates (x from the left, y from the top, pixel centres at +0.5) of a world point.
  glm::dvec2 project(const glm::dvec3& p, int width, int height) const;
};

// A motion ready to draw: world joint positions (aligned) for every frame, the centre-of-mass
// path, and the bones with their radii.
struct Track {
  double frame_time = 1.0 / 120.0;
  int frames = 0;
  int joints = 0;
  std::vector<glm::dvec3> positions;  // frames * joints
  std::vector<glm::dvec3> com;        // frames
  // Sphere mode: the ball's centre per frame (stimulus::sphere_path: the centre of mass in flight,
  // at rest on the ground before and after) and its radius, m.
  std::vector<glm::dvec3> sphere;
  double sphere_radius = 0.12;
  struct Bone { int from, to; double r0, r1; };
  std::vector<Bone> bones;
  std::vector<double> joint_radius;   // per joint: the radius of the ball drawn there (0: none)
  int head = -1, head_end = -1;
  double duration() const { return (frames - 1) * frame_time; }
  // Joint positions and centre of mass at time t (s), interpolated; `out` has `joints` entries.
  void pose_at(double t, std::span<glm::dvec3> out, glm::dvec3& com_out) const;
  // The sphere's centre at time t (s), interpolated.
  glm::dvec3 sphere_at(double t) const;
};

// Aligns the motion (flight-based when it has one) and precomputes its track. A skeleton
// without CMU joint names gets its root as the centre of mass; a motion without a flight has
// its sphere on the centre of mass throughout.
Track make_track(const stimulus::Motion& motion, const stimulus::SphereOptions& sphere = {});

}  // namespace ballistic::display
