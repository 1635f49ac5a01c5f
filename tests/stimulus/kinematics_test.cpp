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

TEST(Kinematics, ChainMatchesHandComputation) {
  // Root at (1, 2, 3) turned 90 degrees about Y; a child 1 m along +X from it turned 90 about Z;
  // an End Site 1 m along +X from the child.
  const std::string text =
      "HIERARCHY\nROOT A\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\n"
      " JOINT B\n {\n  OFFSET 1 0 0\n  CHANNELS 3 Zrotation Yrotation Xrotation\n  End Site\n  {\n   OFFSET 1 0 0\n  }\n }\n}\n"
      "MOTION\nFrames: 1\nFrame Time: 0.1\n1 2 3 0 90 0 90 0 0\n";
  const Motion m = parse_bvh(text, "chain", {1.0});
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
