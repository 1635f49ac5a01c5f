#include "ballistic/stimulus/centre_of_mass.h"

#include <stdexcept>

#include "ballistic/stimulus/kinematics.h"

namespace ballistic::stimulus {

std::span<const Segment> de_leva_1996_segments() {
  // de Leva (1996) Table 4, male. Endpoints as CMU joints: the head runs from the vertex (the
  // head's End Site) to the cervicale (Neck1, the base of the neck); the trunk from the cervicale
  // to the mid-hip (Hips); hands from the wrist to the finger base; feet from the ankle to the toe
  // tip (CMU has no heel joint, so the foot's fraction is taken from the ankle).
  static const Segment table[] = {
      {"head", "Head/End", "Neck1", 0.0694, 0.5002},
      {"trunk", "Neck1", "Hips", 0.4346, 0.5138},
      {"left upper arm", "LeftArm", "LeftForeArm", 0.0271, 0.5772},
      {"left forearm", "LeftForeArm", "LeftHand", 0.0162, 0.4574},
      {"left hand", "LeftHand", "LFingers", 0.0061, 0.7900},
      {"right upper arm", "RightArm", "RightForeArm", 0.0271, 0.5772},
      {"right forearm", "RightForeArm", "RightHand", 0.0162, 0.4574},
      {"right hand", "RightHand", "RFingers", 0.0061, 0.7900},
      {"left thigh", "LeftUpLeg", "LeftLeg", 0.1416, 0.4095},
      {"left shank", "LeftLeg", "LeftFoot", 0.0433, 0.4459},
      {"left foot", "LeftFoot", "LeftToeBase/End", 0.0137, 0.4415},
      {"right thigh", "RightUpLeg", "RightLeg", 0.1416, 0.4095},
      {"right shank", "RightLeg", "RightFoot", 0.0433, 0.4459},
      {"right foot", "RightFoot", "RightToeBase/End", 0.0137, 0.4415},
  };
  return table;
}

CentreOfMass::CentreOfMass(const Skeleton& sk, ComModel model) {
  if (sk.joints.empty()) throw std::invalid_argument("centre of mass: the skeleton has no joints");
  if (model == ComModel::Root) {
    segments_.push_back({0, 0, 1.0, 0.0});
    return;
  }
  double total = 0.0;
  for (const Segment& s : de_leva_1996_segments()) {
    const int p = sk.find(s.proximal), d = sk.find(s.distal);
    if (p < 0 || d < 0)
      throw std::invalid_argument("centre of mass: the skeleton has no joint '" + (p < 0 ? s.proximal : s.distal) +
                                  "' needed by the de Leva (1996) " + s.name + " segment (use the root model)");
    segments_.push_back({p, d, s.mass_fraction, s.com_fraction});
    total += s.mass_fraction;
  }
  for (Bound& b : segments_) b.mass /= total;  // the printed fractions sum to 1 within rounding
}

glm::dvec3 CentreOfMass::operator()(std::span<const glm::dvec3> pos) const {
  glm::dvec3 c(0.0);
  for (const Bound& b : segments_) c += b.mass * (pos[b.proximal] + b.along * (pos[b.distal] - pos[b.proximal]));
  return c;
}

std::vector<glm::dvec3> centre_of_mass_path(const Skeleton& sk, std::span<const glm::dvec3> positions, ComModel model) {
  const std::size_t n = sk.joints.size();
  if (n == 0 || positions.size() % n != 0)
    throw std::invalid_argument("centre of mass: the positions are not whole frames of the skeleton");
  const CentreOfMass com(sk, model);
  std::vector<glm::dvec3> path(positions.size() / n);
  for (std::size_t f = 0; f < path.size(); ++f) path[f] = com(positions.subspan(f * n, n));
  return path;
}

std::vector<glm::dvec3> centre_of_mass_path(const Motion& m, ComModel model) {
  return centre_of_mass_path(m.skeleton, joint_positions(m), model);
}

}  // namespace ballistic::stimulus
