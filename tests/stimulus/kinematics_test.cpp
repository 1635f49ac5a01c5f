#include <cmath>
#include <numeric>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include "ballistic/stimulus/bvh.h"
#include "ballistic/stimulus/centre_of_mass.h"
#include "ballistic/stimulus/kinematics.h"
#include "ballistic/stimulus/synthetic.h"
#include "support.h"

using namespace ballistic::stimulus;
using namespace ballistic::testing;

TEST(Kinematics, AxisRotationsAreRightHanded) {
  const glm::dvec3 y(0, 1, 0), z(0, 0, 1), x(1, 0, 0);
  const auto near = [](glm::dvec3 a, glm::dvec3 b) { return glm::length(a - b) < 1e-12; };
  EXPECT_TRUE(near(axis_rotation(0, 90) * y, z));
  EXPECT_TRUE(near(axis_rotation(1, 90) * z, x));
  EXPECT_TRUE(near(axis_rotation(2, 90) * x, y));
}

namespace {

// A root A with six channels, a child B 1 m along +X with three rotations (Z, Y, X), and B's End
// Site at `end_site`; one frame per line of `frames` (9 channel values each).
Motion chain(const std::string& end_site, const std::vector<std::string>& frames) {
  std::string text =
      "HIERARCHY\nROOT A\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\n"
      " JOINT B\n {\n  OFFSET 1 0 0\n  CHANNELS 3 Zrotation Yrotation Xrotation\n  End Site\n  {\n   OFFSET " + end_site +
      "\n  }\n }\n}\nMOTION\nFrames: " + std::to_string(frames.size()) + "\nFrame Time: 0.1\n";
  for (const std::string& f : frames) text += f + "\n";
  return parse_bvh(text, "chain", {1.0});
}

}  // namespace

TEST(Kinematics, ChainMatchesHandComputation) {
  // Root at (1, 2, 3) turned 90 degrees about Y; a child 1 m along +X from it turned 90 about Z;
  // an End Site 1 m along +X from the child.
  const Motion m = chain("1 0 0", {"1 2 3 0 90 0 90 0 0"});
  std::vector<glm::dvec3> p(3);
  forward_kinematics(m.skeleton, m.frame(0), p);
  // Yaw 90 maps +X to -Z: B at (1, 2, 2). B's Z-roll turns its +X into +Y, then the root's yaw
  // leaves +Y alone: the End Site is 1 m above B.
  EXPECT_NEAR(glm::length(p[0] - glm::dvec3(1, 2, 3)), 0.0, 1e-12);
  EXPECT_NEAR(glm::length(p[1] - glm::dvec3(1, 2, 2)), 0.0, 1e-12);
  EXPECT_NEAR(glm::length(p[2] - glm::dvec3(1, 3, 2)), 0.0, 1e-12);
}

TEST(Kinematics, CmuZeroPoseHeightMatchesManifest) {
  BALLISTIC_REQUIRE_SHARED();
  for (const auto& row : read_tsv(mocap_dir() / "MANIFEST.tsv")) {
    const Motion m = read_bvh(mocap_dir() / row.at("file"));
    std::vector<double> zero(m.skeleton.channel_count, 0.0);
    std::vector<glm::dvec3> p(m.skeleton.joints.size());
    forward_kinematics(m.skeleton, zero, p);
    // The lower toe End Site (the right one: the zero pose is not symmetric) to the head's.
    const double toe = std::min(p[m.skeleton.find("LeftToeBase/End")].y, p[m.skeleton.find("RightToeBase/End")].y);
    const double h = p[m.skeleton.find("Head/End")].y - toe;
    EXPECT_NEAR(h, std::stod(row.at("skeleton_height_m")), 0.01) << row.at("file");
  }
}

TEST(CentreOfMass, DeLevaFractionsSumToOne) {
  double total = 0;
  for (const Segment& s : de_leva_1996_segments()) {
    total += s.mass_fraction;
    EXPECT_GT(s.com_fraction, 0.0);
    EXPECT_LT(s.com_fraction, 1.0);
  }
  EXPECT_NEAR(total, 1.0, 1e-3);
}

TEST(CentreOfMass, StandingBodyCentreIsNearTheHips) {
  // An upright adult's centre of mass sits at about 55-58 % of stature, over the feet.
  const Motion m = builtin_jump(1);
  const auto com = centre_of_mass_path(m);
  std::vector<glm::dvec3> p(m.skeleton.joints.size());
  forward_kinematics(m.skeleton, m.frame(0), p);
  const double stature = p[m.skeleton.find("Head/End")].y;
  EXPECT_NEAR(com[0].y / stature, 0.565, 0.03);
  EXPECT_NEAR(com[0].x, 0.0, 1e-9);  // left-right symmetric pose
  const auto root = centre_of_mass_path(m, ComModel::Root);
  EXPECT_DOUBLE_EQ(root[0].y, m.frame(0)[1]);
}

TEST(CentreOfMass, SkeletonWithoutCmuNamesIsRefusedByName) {
  Skeleton sk;
  sk.joints.push_back(Joint{"Pelvis", -1, {}, {Channel::Xposition}, 0, false});
  sk.channel_count = 1;
  try {
    CentreOfMass c(sk);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'Head/End'"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(CentreOfMass(sk, ComModel::Root));
}

// Angles of exactly 0 (most of the built-ins' channels) are skipped as the identity: the chain
// with a 0 beside a 1e-9 degree turn lands where a direct product of the turns puts it.
TEST(Kinematics, ZeroAnglesGiveTheSamePoseAsNearZeroOnes) {
  const Motion m = chain("0 1 0", {"0.5 1 0 0 30 0 0 0 40", "0.5 1 0 1e-9 30 1e-9 1e-9 1e-9 40"});
  std::vector<glm::dvec3> exact(3), near_zero(3);
  forward_kinematics(m.skeleton, m.frame(0), exact);
  forward_kinematics(m.skeleton, m.frame(1), near_zero);
  // B = A + R_y(30) (1, 0, 0); its End Site = B + R_y(30) R_x(40) (0, 1, 0).
  const glm::dvec3 b = glm::dvec3(0.5, 1, 0) + axis_rotation(1, 30) * glm::dvec3(1, 0, 0);
  const glm::dvec3 end = b + axis_rotation(1, 30) * axis_rotation(0, 40) * glm::dvec3(0, 1, 0);
  for (int j = 0; j < 3; ++j) EXPECT_NEAR(glm::length(exact[j] - near_zero[j]), 0.0, 1e-9) << j;
  EXPECT_NEAR(glm::length(exact[1] - b), 0.0, 1e-12);
  EXPECT_NEAR(glm::length(exact[2] - end), 0.0, 1e-12);
}

// The lowest joint and the centre of mass from one pass of joint_positions are those of the
// motion itself; positions that are not whole frames are refused.
TEST(Kinematics, HeightsAndCentreOfMassFromJointPositions) {
  const Motion m = builtin_jump(2);
  const std::size_t n = m.skeleton.joints.size();
  const std::vector<glm::dvec3> all = joint_positions(m);
  const std::vector<double> lowest = lowest_joint_heights(all, n);
  const std::vector<glm::dvec3> com = centre_of_mass_path(m.skeleton, all);
  ASSERT_EQ(lowest.size(), static_cast<std::size_t>(m.frames));
  ASSERT_EQ(com.size(), static_cast<std::size_t>(m.frames));
  const CentreOfMass mass(m.skeleton);
  std::vector<glm::dvec3> pose(n);
  for (int f = 0; f < m.frames; f += 17) {
    forward_kinematics(m.skeleton, m.frame(f), pose);
    double y = pose[0].y;
    for (const auto& p : pose) y = std::min(y, p.y);
    EXPECT_EQ(lowest[f], y) << f;
    EXPECT_EQ(com[f], mass(pose)) << f;
  }
  const std::span<const glm::dvec3> partial(all.data(), n + 1);
  EXPECT_THROW(lowest_joint_heights(partial, n), std::invalid_argument);
  EXPECT_THROW(centre_of_mass_path(m.skeleton, partial), std::invalid_argument);
}
