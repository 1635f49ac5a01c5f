#include "ballistic/display/scene.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>

#include <glm/ext/matrix_clip_space.hpp>
#include <glm/ext/matrix_transform.hpp>
#include <glm/geometric.hpp>

#include "ballistic/stimulus/align.h"
#include "ballistic/stimulus/centre_of_mass.h"
#include "ballistic/stimulus/kinematics.h"
#include "ballistic/stimulus/source_jump.h"

namespace ballistic::display {

glm::dmat4 Camera::view() const { return glm::lookAt(eye, target, glm::dvec3(0, 1, 0)); }

glm::dmat4 Camera::projection(double aspect) const {
  return glm::perspective(glm::radians(fov_y_degrees), aspect, near_plane, far_plane);
}

glm::dvec2 Camera::project(const glm::dvec3& p, int width, int height) const {
  const glm::dvec4 clip = projection(static_cast<double>(width) / height) * view() * glm::dvec4(p, 1.0);
  const glm::dvec3 ndc = glm::dvec3(clip) / clip.w;
  return {(ndc.x * 0.5 + 0.5) * width, (1.0 - (ndc.y * 0.5 + 0.5)) * height};
}

namespace {
// The frames either side of time t (s) in a track of `frames` frames, and the weight of the later.
struct Between { int i0, i1; double w; };
Between between(double t, double frame_time, int frames) {
  const double s = std::clamp(t / frame_time, 0.0, static_cast<double>(frames - 1));
  const int i0 = std::min(static_cast<int>(s), frames - 1);
  return {i0, std::min(i0 + 1, frames - 1), s - i0};
}
}  // namespace

void Track::pose_at(double t, std::span<glm::dvec3> out, glm::dvec3& com_out) const {
  const auto [i0, i1, w] = between(t, frame_time, frames);
  for (int j = 0; j < joints; ++j)
    out[j] = positions[i0 * joints + j] + w * (positions[i1 * joints + j] - positions[i0 * joints + j]);
  com_out = com[i0] + w * (com[i1] - com[i0]);
}

glm::dvec3 Track::sphere_at(double t) const {
  const auto [i0, i1, w] = between(t, frame_time, frames);
  return sphere[i0] + w * (sphere[i1] - sphere[i0]);
}

namespace {

// Limb radii (m) of the bone that starts at a joint, by CMU joint name: start and end.
std::pair<double, double> bone_radii(const std::string& name) {
  const auto has = [&](const char* s) { return name.find(s) != std::string::npos; };
  if (has("UpLeg")) return {0.075, 0.055};
  if (has("Leg")) return {0.052, 0.04};
  if (has("Foot")) return {0.04, 0.035};
  if (has("Toe")) return {0.033, 0.028};
  if (has("HipJoint")) return {0.1, 0.09};
  if (has("Shoulder")) return {0.06, 0.05};
  if (has("ForeArm")) return {0.035, 0.03};
  if (has("Arm")) return {0.045, 0.036};
  if (has("Hand") || has("Finger") || has("Thumb")) return {0.028, 0.022};
  if (name == "Neck1" || name == "Neck") return {0.05, 0.05};
  if (name == "Head") return {0.0, 0.0};  // drawn as a ball
  if (has("Spine") || has("LowerBack") || name == "Hips") return {0.13, 0.14};
  return {0.04, 0.04};
}

}  // namespace

Track make_track(const stimulus::Motion& motion, const stimulus::SphereOptions& sphere) {
  if (motion.frames < 1 || motion.skeleton.joints.empty()) throw std::invalid_argument("the motion has no frames");
  // Align: flight-based when the motion has a flight, otherwise from its overall travel.
  stimulus::Alignment al;
  std::optional<stimulus::FlightPhase> flight;
  try {
    const stimulus::SourceJump s = stimulus::prepare_source(motion);
    al = stimulus::alignment_for(motion, s.ground, s.com_fit.direction());
    flight = s.flight;
  } catch (const std::exception&) {
    const auto lowest = stimulus::lowest_joint_heights(motion);
    const double ground = *std::min_element(lowest.begin(), lowest.end());
    const auto cols = motion.skeleton.root_position_columns();
    glm::dvec3 dir(1, 0, 0);
    if (cols[0] >= 0 && cols[2] >= 0) {
      const auto a = motion.frame(0), b = motion.frame(motion.frames - 1);
      const glm::dvec3 d(b[cols[0]] - a[cols[0]], 0, b[cols[2]] - a[cols[2]]);
      if (glm::length(d) > 1e-6) dir = glm::normalize(d);
    }
    al = cols[0] >= 0 && cols[2] >= 0 ? stimulus::alignment_for(motion, ground, dir) : stimulus::Alignment{};
    if (cols[0] < 0 || cols[2] < 0) al.translation = {0, -ground, 0};
  }
  Track t;
  t.frame_time = motion.frame_time;
  t.frames = motion.frames;
  t.joints = static_cast<int>(motion.skeleton.joints.size());
  const auto raw = joint_positions(motion);
  t.positions.resize(raw.size());
  for (std::size_t i = 0; i < raw.size(); ++i) t.positions[i] = al.apply(raw[i]);
  std::vector<glm::dvec3> com;
  try {
    com = centre_of_mass_path(motion, stimulus::ComModel::DeLeva1996);
  } catch (const std::invalid_argument&) {
    com = centre_of_mass_path(motion, stimulus::ComModel::Root);
  }
  t.com.resize(com.size());
  for (std::size_t i = 0; i < com.size(); ++i) t.com[i] = al.apply(com[i]);
  t.sphere_radius = sphere.radius;
  t.sphere = flight ? stimulus::sphere_path(t.com, *flight, t.frame_time, 0.0, sphere) : t.com;  // the ground is at y = 0
  t.joint_radius.assign(t.joints, 0.0);
  for (int j = 0; j < t.joints; ++j) {
    const stimulus::Joint& joint = motion.skeleton.joints[j];
    if (joint.parent < 0) continue;
    const auto [r0, r1] = bone_radii(motion.skeleton.joints[joint.parent].name);
    if (r0 <= 0) continue;
    // A bone of no length (CMU's hip joints and lower back sit on the root) has no outline of its
    // own: its joints' balls, which take its radii, draw it.
    const bool moves_apart = std::any_of(joint.channels.begin(), joint.channels.end(), [](stimulus::Channel c) { return !stimulus::is_rotation(c); });
    if (glm::length(joint.offset) > 1e-9 || moves_apart) t.bones.push_back({joint.parent, j, r0, r1});
    t.joint_radius[joint.parent] = std::max(t.joint_radius[joint.parent], r0);
    t.joint_radius[j] = std::max(t.joint_radius[j], r1);
  }
  t.head = motion.skeleton.find("Head");
  t.head_end = motion.skeleton.find("Head/End");
  if (t.head >= 0 && t.head_end >= 0) t.joint_radius[t.head] = std::max(t.joint_radius[t.head], 0.0);
  return t;
}

}  // namespace ballistic::display
