#include "ballistic/stimulus/synthetic.h"

#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include <glm/geometric.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec4.hpp>

#include "ballistic/core/constants.h"
#include "ballistic/stimulus/centre_of_mass.h"
#include "ballistic/stimulus/kinematics.h"

namespace ballistic::stimulus {
namespace {

// A sagittal pose in world pitch angles (degrees), each positive when the segment's far end
// swings forward (+Z) or, for the foot, when the toes point down.
enum PoseAngle { kPelvis, kSpine, kThigh, kShank, kFoot, kArm, kElbow, kPoseSize };
using Pose = std::array<double, kPoseSize>;

Pose operator+(Pose a, const Pose& b) { for (int i = 0; i < kPoseSize; ++i) a[i] += b[i]; return a; }
Pose operator*(double s, Pose a) { for (double& x : a) x *= s; return a; }

struct Key {
  double t;      // s
  Pose q;        // degrees
  Pose qd;       // degrees per second
};

// Cubic Hermite interpolation through keys, continuous in value and velocity.
Pose hermite(const std::vector<Key>& keys, double t) {
  if (t <= keys.front().t) return keys.front().q;
  if (t >= keys.back().t) return keys.back().q;
  std::size_t k = 0;
  while (t > keys[k + 1].t) ++k;
  const Key& a = keys[k];
  const Key& b = keys[k + 1];
  const double h = b.t - a.t, u = (t - a.t) / h;
  const double h00 = (1 + 2 * u) * (1 - u) * (1 - u), h10 = u * (1 - u) * (1 - u);
  const double h01 = u * u * (3 - 2 * u), h11 = u * u * (u - 1);
  Pose q;
  for (int i = 0; i < kPoseSize; ++i) q[i] = h00 * a.q[i] + h10 * h * a.qd[i] + h01 * b.q[i] + h11 * h * b.qd[i];
  return q;
}

// The skeleton: CMU's joint names and channel layout, proportions of a 1.74 m adult, standing
// straight with arms hanging in the zero pose. Metres.
Skeleton make_skeleton() {
  Skeleton sk;
  const std::vector<Channel> rot = {Channel::Zrotation, Channel::Yrotation, Channel::Xrotation};
  auto add = [&](const std::string& name, int parent, glm::dvec3 offset, bool end = false) {
    Joint j{name, parent, offset, {}, sk.channel_count, end};
    if (!end) j.channels = rot;
    if (parent < 0)
      j.channels = {Channel::Xposition, Channel::Yposition, Channel::Zposition,
                    Channel::Zrotation, Channel::Yrotation, Channel::Xrotation};
    sk.channel_count += static_cast<int>(j.channels.size());
    sk.joints.push_back(j);
    return static_cast<int>(sk.joints.size()) - 1;
  };
  const int hips = add("Hips", -1, {0, 0, 0});
  for (int side = 0; side < 2; ++side) {
    const double x = side == 0 ? 1.0 : -1.0;
    const std::string s = side == 0 ? "Left" : "Right";
    int j = add(side == 0 ? "LHipJoint" : "RHipJoint", hips, {0, 0, 0});
    j = add(s + "UpLeg", j, {0.09 * x, -0.07, 0.0});
    j = add(s + "Leg", j, {0.0, -0.43, 0.0});
    j = add(s + "Foot", j, {0.0, -0.42, 0.0});
    j = add(s + "ToeBase", j, {0.0, -0.06, 0.13});
    add(s + "ToeBase/End", j, {0.0, 0.0, 0.06}, true);
  }
  int j = add("LowerBack", hips, {0, 0, 0});
  j = add("Spine", j, {0.0, 0.12, 0.0});
  const int spine1 = add("Spine1", j, {0.0, 0.14, 0.0});
  j = add("Neck", spine1, {0, 0, 0});
  j = add("Neck1", j, {0.0, 0.18, 0.0});
  j = add("Head", j, {0.0, 0.11, 0.01});
  add("Head/End", j, {0.0, 0.19, 0.0}, true);
  for (int side = 0; side < 2; ++side) {
    const double x = side == 0 ? 1.0 : -1.0;
    const std::string s = side == 0 ? "Left" : "Right";
    const std::string c = side == 0 ? "L" : "R";
    int a = add(s + "Shoulder", spine1, {0, 0, 0});
    a = add(s + "Arm", a, {0.18 * x, 0.16, 0.0});
    a = add(s + "ForeArm", a, {0.0, -0.29, 0.0});
    const int hand = add(s + "Hand", a, {0.0, -0.25, 0.0});
    a = add(s + "FingerBase", hand, {0, 0, 0});
    a = add(c + "Fingers", a, {0.0, -0.08, 0.0});
    add(c + "Fingers/End", a, {0.0, -0.06, 0.0}, true);
    a = add(c + "Thumb", hand, {0, 0, 0});
    add(c + "Thumb/End", a, {0.0, -0.05, 0.03}, true);
  }
  return sk;
}

// Writes a pose's joint rotations into a frame row (root translation untouched). Local X
// rotations follow from world pitches: a segment hanging down turns forward under a negative X
// rotation, the foot points its toes down under a positive one.
void write_pose(const Skeleton& sk, const Pose& q, std::span<double> row) {
  auto set_x = [&](const std::string& name, double degrees) {
    const Joint& j = sk.joints[sk.find(name)];
    row[j.first_channel + static_cast<int>(j.channels.size()) - 1] = degrees;  // Xrotation is last
  };
  const double trunk = q[kPelvis] + q[kSpine];
  set_x("Hips", q[kPelvis]);
  set_x("Spine", 0.5 * q[kSpine]);
  set_x("Spine1", 0.5 * q[kSpine]);
  set_x("Neck1", -0.6 * trunk);
  for (const char* s : {"Left", "Right"}) {
    const std::string side = s;
    set_x(side + "UpLeg", -q[kThigh] - q[kPelvis]);
    set_x(side + "Leg", q[kThigh] - q[kShank]);
    set_x(side + "Foot", q[kFoot] + q[kShank]);
    set_x(side + "ToeBase", -q[kFoot]);  // the toes stay flat on the ground
    set_x(side + "Arm", -q[kArm] - trunk);
    set_x(side + "ForeArm", -q[kElbow]);
  }
}

struct Body {
  Skeleton skeleton;
  CentreOfMass com;
  int toe;
  mutable std::vector<double> row;
  mutable std::vector<glm::dvec3> pose;
  Body() : skeleton(make_skeleton()), com(skeleton), toe(skeleton.find("LeftToeBase")),
           row(skeleton.channel_count, 0.0), pose(skeleton.joints.size()) {}
  // Centre of mass and left toe base, relative to the root position, for pose q.
  std::pair<glm::dvec3, glm::dvec3> relative(const Pose& q) const {
    std::fill(row.begin(), row.end(), 0.0);
    write_pose(skeleton, q, row);
    forward_kinematics(skeleton, row, pose);
    return {com(pose), pose[toe]};
  }
  // Centre of mass relative to the planted toe, (y, z) only.
  glm::dvec2 com_over_toe(const Pose& q) const {
    auto [c, t] = relative(q);
    return {c.y - t.y, c.z - t.z};
  }
  // Centre of mass relative to the root, (y, z) only.
  glm::dvec2 com_over_root(const Pose& q) const {
    auto [c, t] = relative(q);
    (void)t;
    return {c.y, c.z};
  }
  // The rates (m/s) of the centre of mass over the planted toe and over the root for pose
  // velocity qd (degrees per second), by central differences: (toe y, toe z, root y, root z).
  glm::dvec4 com_rates(const Pose& q, const Pose& qd) const {
    const double h = 1e-4;
    const glm::dvec2 toe = (com_over_toe(q + h * qd) - com_over_toe(q + (-h) * qd)) / (2 * h);
    const glm::dvec2 root = (com_over_root(q + h * qd) - com_over_root(q + (-h) * qd)) / (2 * h);
    return {toe, root};
  }
  // Pose velocity base + sum a_i u_i whose centre of mass moves at v over the planted toe and
  // stands still relative to the root: at toe-off and touch-down the pelvis moves with the centre
  // of mass, as a real one does, so the root's flight starts and ends as the parabola's.
  Pose solve_velocity(const Pose& q, const Pose& base, const std::array<Pose, 4>& u, glm::dvec2 v) const {
    glm::dmat4 jacobian;
    for (int i = 0; i < 4; ++i) jacobian[i] = com_rates(q, u[i]);  // the rates are linear in qd
    if (std::abs(glm::determinant(jacobian)) < 1e-12) throw std::runtime_error("synthetic jump: singular push-off");
    const glm::dvec4 a = glm::inverse(jacobian) * (glm::dvec4(v, 0.0, 0.0) - com_rates(q, base));
    return base + a[0] * u[0] + a[1] * u[1] + a[2] * u[2] + a[3] * u[3];
  }
  // Pose q moved along directions c1 and c2 until its centre of mass sits at `target` relative
  // to the root (Newton's method; the flight's poses are a few degrees from there).
  Pose place_com(const Pose& q, const Pose& c1, const Pose& c2, glm::dvec2 target) const {
    double a = 0, b = 0;
    const double h = 1e-4;
    for (int iteration = 0; iteration < 20; ++iteration) {
      const Pose here = q + a * c1 + b * c2;
      const glm::dvec2 r = com_over_root(here) - target;
      if (glm::length(r) < 1e-11) return here;
      const glm::dvec2 j1 = (com_over_root(here + h * c1) - com_over_root(here + (-h) * c1)) / (2 * h);
      const glm::dvec2 j2 = (com_over_root(here + h * c2) - com_over_root(here + (-h) * c2)) / (2 * h);
      const double det = j1.x * j2.y - j2.x * j1.y;
      if (std::abs(det) < 1e-12) break;
      a -= (r.x * j2.y - j2.x * r.y) / det;
      b -= (j1.x * r.y - r.x * j1.y) / det;
    }
    throw std::runtime_error("synthetic jump: cannot hold the centre of mass over the pelvis in flight");
  }
};

// Height of the toe base above the floor when planted, metres (the toe's thickness).
constexpr double kToeHeight = 0.02;

// Key poses, before scaling by crouch depth and arm swing.
Pose stand_pose() { return {4, 0, 0, 0, 0, 0, 8}; }

struct Plan {
  std::vector<Key> keys;
  double takeoff, landing;  // s
  glm::dvec3 com_takeoff;   // m
  glm::dvec3 toe_start, toe_end;
  glm::dvec2 com_over_root_takeoff, com_over_root_touchdown;  // (y, z), m
};

// In flight the pelvis and thighs pitch a few degrees off the keyed poses so that the centre of
// mass moves relative to the root smoothly (smoothstep in time) from its takeoff place to its
// touch-down place, as a real pelvis rides near the centre of mass instead of swinging about it.
const Pose kUpperBody = {1, 0, 0, 0, 0, 0, 0};
const Pose kLegs = {0, 0, 1, 0, 0, 0, 0};

Plan plan_jump(const Body& body, const SyntheticJumpParams& p) {
  if (!(p.takeoff_horizontal >= 0.0 && p.takeoff_horizontal <= 3.0) || !(p.takeoff_vertical >= 1.0 && p.takeoff_vertical <= 3.5))
    throw std::invalid_argument("synthetic jump: takeoff velocity must be 0-3 m/s horizontal and 1-3.5 m/s vertical");
  if (!(p.gravity <= -1.0 && p.gravity >= -30.0)) throw std::invalid_argument("synthetic jump: gravity must be in [-30, -1] m/s^2");
  if (!(p.crouch_depth >= 0.5 && p.crouch_depth <= 1.3)) throw std::invalid_argument("synthetic jump: crouch depth must be in [0.5, 1.3]");
  if (!(p.arm_swing >= 0.0 && p.arm_swing <= 1.5)) throw std::invalid_argument("synthetic jump: arm swing must be in [0, 1.5]");
  if (!(p.frame_rate >= 24.0 && p.frame_rate <= 1000.0)) throw std::invalid_argument("synthetic jump: frame rate must be in [24, 1000] Hz");
  const double c = p.crouch_depth, a = p.arm_swing;
  const Pose stand = stand_pose();
  const Pose crouch = {26 * c, 14 * c, 50 * c, -32 * c, 0, -55 * a, 15};
  const Pose takeoff = {26, 10, -5, -30, 40, 100 * a, 15};
  const Pose tuck = {18, 12, 50, -30, 30, 75 * a, 30};
  const Pose touchdown = {14, 10, 48, 10, 12, 45 * a, 20};
  const Pose absorb = {22, 12, 45, -22, 0, 15 * a, 30};

  // Push-off: the leg extends (u1) and the body rotates forward over the toes (u2); the arms and
  // trunk keep their own swing (base).
  const Pose u1 = {0, 0, -1, 1, 1, 0, 0};
  const Pose u2 = {1, 0, -1, -1, 1, 0, 0};
  const std::array<Pose, 4> u = {u1, u2, kUpperBody, Pose{0, 0, 0, 0, 0, 1, 0}};
  const Pose takeoff_base = {0, 0, 0, 0, 0, 250 * a, 0};
  const Pose landing_base = {0, 0, 0, 0, 0, -150 * a, 0};

  Plan plan;
  const double t_crouch = 0.3, t_bottom = 0.85;
  plan.takeoff = 1.25;
  const glm::dvec2 v_to(p.takeoff_vertical, p.takeoff_horizontal);
  const Pose qd_to = body.solve_velocity(takeoff, takeoff_base, u, v_to);

  // Flight: the centre of mass rises from its takeoff height until the toes are back down.
  const glm::dvec2 rel_to = body.com_over_toe(takeoff);
  const glm::dvec2 rel_td = body.com_over_toe(touchdown);
  const double dy = rel_td.x - rel_to.x;  // landing com height minus takeoff, toes at the same level
  const double disc = p.takeoff_vertical * p.takeoff_vertical + 2 * p.gravity * dy;
  if (disc < 0) throw std::invalid_argument("synthetic jump: too low to land");
  const double flight = (p.takeoff_vertical + std::sqrt(disc)) / -p.gravity;
  plan.landing = plan.takeoff + flight;
  const glm::dvec2 v_td(p.takeoff_vertical + p.gravity * flight, p.takeoff_horizontal);
  const Pose qd_td = body.solve_velocity(touchdown, landing_base, u, v_td);
  const Pose qd_tuck = (1.0 / flight) * (touchdown + (-1.0) * takeoff);

  plan.keys = {
      {0.0, stand, {}},
      {t_crouch, stand, {}},
      {t_bottom, crouch, {}},
      {plan.takeoff, takeoff, qd_to},
      {plan.takeoff + 0.3 * flight, tuck, qd_tuck},
      {plan.landing, touchdown, qd_td},
      {plan.landing + 0.32, absorb, {}},
      {plan.landing + 0.85, stand, {}},
      {plan.landing + 1.15, stand, {}},
  };

  // Toes planted at the start (root over the origin, left toe base where the stand pose puts it).
  const auto [com0, toe0] = body.relative(stand);
  (void)com0;
  plan.toe_start = {toe0.x, kToeHeight, toe0.z};
  const auto [com_to, toe_to] = body.relative(takeoff);
  plan.com_takeoff = plan.toe_start + (com_to - toe_to);
  const glm::dvec3 com_td = plan.com_takeoff + glm::dvec3(0.0, p.takeoff_vertical * flight + 0.5 * p.gravity * flight * flight,
                                                          p.takeoff_horizontal * flight);
  const auto [c_td, t_td] = body.relative(touchdown);
  plan.toe_end = com_td - (c_td - t_td);
  plan.com_over_root_takeoff = body.com_over_root(takeoff);
  plan.com_over_root_touchdown = body.com_over_root(touchdown);
  return plan;
}

}  // namespace

std::span<const SyntheticJumpParams> builtin_jump_params() {
  static const SyntheticJumpParams params[] = {
      {1.30, 1.85, core::kGravity, 0.90, 0.9, 120.0}, {1.45, 2.10, core::kGravity, 1.00, 1.0, 120.0},
      {1.60, 1.90, core::kGravity, 1.00, 1.1, 120.0}, {1.40, 2.00, core::kGravity, 0.95, 1.0, 120.0},
      {1.70, 2.15, core::kGravity, 1.10, 1.1, 120.0}, {1.55, 1.95, core::kGravity, 1.00, 0.9, 120.0},
      {1.50, 2.05, core::kGravity, 1.05, 1.0, 120.0},
  };
  return params;
}

SyntheticTiming synthetic_timing(const SyntheticJumpParams& p) {
  const Body body;
  const Plan plan = plan_jump(body, p);
  return {plan.takeoff, plan.landing};
}

Motion synthetic_jump(const SyntheticJumpParams& p) {
  const Body body;
  const Plan plan = plan_jump(body, p);
  Motion m;
  m.skeleton = body.skeleton;
  m.frame_time = 1.0 / p.frame_rate;
  m.metres_per_unit = kCmuMetresPerUnit;
  m.frames = static_cast<int>(std::floor(plan.keys.back().t * p.frame_rate)) + 1;
  const int cc = m.skeleton.channel_count;
  m.values.assign(static_cast<std::size_t>(m.frames) * cc, 0.0);
  for (int f = 0; f < m.frames; ++f) {
    const double t = f * m.frame_time;
    Pose q = hermite(plan.keys, t);
    if (t > plan.takeoff && t < plan.landing) {
      const double x = (t - plan.takeoff) / (plan.landing - plan.takeoff), s = x * x * (3 - 2 * x);
      const glm::dvec2 target = plan.com_over_root_takeoff + s * (plan.com_over_root_touchdown - plan.com_over_root_takeoff);
      q = body.place_com(q, kUpperBody, kLegs, target);
    }
    const auto [com, toe] = body.relative(q);
    glm::dvec3 root;
    if (t < plan.takeoff) {
      root = plan.toe_start - toe;
    } else if (t <= plan.landing) {
      const double s = t - plan.takeoff;
      const glm::dvec3 c = plan.com_takeoff + glm::dvec3(0.0, p.takeoff_vertical * s + 0.5 * p.gravity * s * s,
                                                         p.takeoff_horizontal * s);
      root = c - com;
    } else {
      root = plan.toe_end - toe;
    }
    auto row = m.frame(f);
    write_pose(m.skeleton, q, row);
    row[0] = root.x; row[1] = root.y; row[2] = root.z;
  }
  return m;
}

Motion builtin_jump(int index) {
  const auto params = builtin_jump_params();
  if (index < 1 || index > static_cast<int>(params.size()))
    throw std::invalid_argument("built-in jump " + std::to_string(index) + " does not exist (1 to " +
                                std::to_string(params.size()) + ")");
  return synthetic_jump(params[index - 1]);
}

}  // namespace ballistic::stimulus
