#include <cmath>
#include <fstream>

#include <gtest/gtest.h>

#include "ballistic/stimulus/bvh.h"
#include "ballistic/stimulus/synthetic.h"
#include "support.h"

using namespace ballistic::stimulus;
using namespace ballistic::testing;

namespace {

void expect_same_motion(const Motion& a, const Motion& b, double tol) {
  ASSERT_EQ(a.frames, b.frames);
  ASSERT_EQ(a.skeleton.channel_count, b.skeleton.channel_count);
  ASSERT_EQ(a.skeleton.joints.size(), b.skeleton.joints.size());
  EXPECT_NEAR(a.frame_time, b.frame_time, 1e-12);
  for (std::size_t i = 0; i < a.skeleton.joints.size(); ++i) {
    const Joint& x = a.skeleton.joints[i];
    const Joint& y = b.skeleton.joints[i];
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.parent, y.parent);
    EXPECT_EQ(x.channels, y.channels);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(x.offset[k], y.offset[k], tol);
  }
  double worst = 0;
  for (std::size_t i = 0; i < a.values.size(); ++i) worst = std::max(worst, std::abs(a.values[i] - b.values[i]));
  EXPECT_LE(worst, tol);
}

}  // namespace

TEST(Bvh, CmuClipsReadWithUnitsAndLayout) {
  BALLISTIC_REQUIRE_SHARED();
  for (const auto& row : read_tsv(mocap_dir() / "MANIFEST.tsv")) {
    const Motion m = read_bvh(mocap_dir() / row.at("file"));
    SCOPED_TRACE(row.at("file"));
    EXPECT_EQ(m.frames, std::stoi(row.at("frames")));
    EXPECT_NEAR(m.fps(), std::stod(row.at("fps")), 0.01);
    EXPECT_EQ(m.skeleton.channel_count, 96);
    int joints = 0;
    for (const Joint& j : m.skeleton.joints) joints += !j.end_site;
    EXPECT_EQ(joints, 31);
    EXPECT_NEAR(m.metres_per_unit, std::stod(row.at("m_per_unit")), 1e-6);
    // The README of the clips: the root stands about 1.01 m high before the jump.
    EXPECT_NEAR(m.frame(0)[1], 1.01, 0.06);
  }
}

TEST(Bvh, RoundTripIsLossless) {
  std::vector<Motion> motions;
  for (const auto& clip : cmu_clips()) motions.push_back(read_bvh(clip));
  for (int i = 1; i <= 7; ++i) motions.push_back(builtin_jump(i));
  for (const Motion& m : motions) {
    const Motion again = parse_bvh(format_bvh(m), "round trip");
    expect_same_motion(m, again, 1e-6);
    // And a second cycle reproduces the text exactly.
    EXPECT_EQ(format_bvh(again), format_bvh(parse_bvh(format_bvh(again), "round trip 2")));
  }
}

TEST(Bvh, ScaleIsALoadOption) {
  const std::string text =
      "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 3 Xposition Yposition Zposition\n"
      " End Site\n {\n  OFFSET 0 10 0\n }\n}\nMOTION\nFrames: 1\nFrame Time: 0.01\n100 50 0\n";
  const Motion cm = parse_bvh(text, "cm", {0.01});
  EXPECT_DOUBLE_EQ(cm.frame(0)[0], 1.0);
  EXPECT_DOUBLE_EQ(cm.skeleton.joints[1].offset.y, 0.1);
  EXPECT_EQ(cm.skeleton.joints[1].name, "Hips/End");
  // Written back in the same unit.
  EXPECT_NE(format_bvh(cm).find("\n100 50 0\n"), std::string::npos);
}

// Every malformed file: a BvhError naming the file and the line of the problem.
struct Malformed { const char* file; int line; const char* fragment; };

class MalformedBvh : public ::testing::TestWithParam<Malformed> {};

TEST_P(MalformedBvh, NamesFileAndLine) {
  const Malformed& c = GetParam();
  const auto path = test_data_dir() / "malformed" / c.file;
  ASSERT_TRUE(std::filesystem::exists(path)) << path;
  try {
    read_bvh(path);
    FAIL() << "no error for " << c.file;
  } catch (const BvhError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path.string() + ":" + std::to_string(c.line) + ":"), std::string::npos) << what;
    EXPECT_NE(what.find(c.fragment), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << "one line: " << what;
  }
}

// The list lives in tests/data/malformed/CASES.tsv, shared with the CLI tests.
std::vector<Malformed> malformed_cases() {
  static std::vector<std::map<std::string, std::string>> rows = read_tsv(test_data_dir() / "malformed" / "CASES.tsv");
  std::vector<Malformed> cases;
  for (const auto& r : rows) cases.push_back({r.at("file").c_str(), std::stoi(r.at("line")), r.at("fragment").c_str()});
  return cases;
}

INSTANTIATE_TEST_SUITE_P(Files, MalformedBvh, ::testing::ValuesIn(malformed_cases()),
                         [](const auto& info) {
                           std::string n = info.param.file;
                           for (char& ch : n) if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           return n;
                         });

TEST(Bvh, MissingFileIsAnError) {
  EXPECT_THROW(read_bvh(test_data_dir() / "no-such-file.bvh"), BvhError);
  EXPECT_THROW(read_bvh(test_data_dir()), BvhError);
}
