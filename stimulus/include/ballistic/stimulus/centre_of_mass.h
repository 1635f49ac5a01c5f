// Whole-body centre of mass from a segment-mass table.
//
// The default table is de Leva (1996), "Adjustments to Zatsiorsky-Seluyanov's segment inertia
// parameters", J. Biomechanics 29(9), Table 4, male: each segment's mass as a fraction of body
// mass and its centre of mass as a fraction of the way from its proximal to its distal end.
// Segments are bound to a skeleton by CMU joint names (Hips, LeftUpLeg, LeftLeg, ...), which the
// built-in synthetic jumps share. ComModel::Root uses the root joint instead.
#pragma once

#include <span>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "ballistic/stimulus/motion.h"

namespace ballistic::stimulus {

enum class ComModel { DeLeva1996, Root };

struct Segment {
  std::string name;
  std::string proximal;       // joint name (End Sites: "<parent>/End")
  std::string distal;
  double mass_fraction;       // of body mass
  double com_fraction;        // from proximal (0) to distal (1)
};

// The de Leva (1996) male table mapped onto CMU joint names; the fractions sum to 1.
std::span<const Segment> de_leva_1996_segments();

// A segment table bound to one skeleton's joint indices.
class CentreOfMass {
 public:
  // Throws std::invalid_argument naming the first joint the skeleton lacks (use ComModel::Root
  // for skeletons with other joint names).
  CentreOfMass(const Skeleton& skeleton, ComModel model = ComModel::DeLeva1996);

  // Centre of mass (metres) from one frame's world joint positions.
  glm::dvec3 operator()(std::span<const glm::dvec3> joint_positions) const;

 private:
  struct Bound { int proximal, distal; double mass, along; };
  std::vector<Bound> segments_;
};

// Centre of mass of every frame, metres.
std::vector<glm::dvec3> centre_of_mass_path(const Motion& motion, ComModel model = ComModel::DeLeva1996);
// The same from joint_positions' output for `skeleton` (throws std::invalid_argument unless it
// holds whole frames), so one pass of kinematics can serve other uses too.
std::vector<glm::dvec3> centre_of_mass_path(const Skeleton& skeleton, std::span<const glm::dvec3> positions,
                                            ComModel model = ComModel::DeLeva1996);

}  // namespace ballistic::stimulus
