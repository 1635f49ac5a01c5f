// The `ballistic` program as a user runs it: exit codes, messages, files written or not.
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support.h"

using namespace ballistic::testing;
namespace fs = std::filesystem;

namespace {

struct Outcome { int status; std::string out, err; };

Outcome run(const std::string& args) {
  const fs::path err_file = fs::temp_directory_path() / ("ballistic-cli-" + std::to_string(::getpid()) + ".err");
  const std::string cmd = std::string(BALLISTIC_EXE) + " " + args + " 2>" + err_file.string();
  Outcome r{};
  FILE* p = popen(cmd.c_str(), "r");
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  std::ifstream e(err_file);
  r.err.assign(std::istreambuf_iterator<char>(e), {});
  fs::remove(err_file);
  return r;
}

fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("ballistic-cli-test-" + std::to_string(::getpid())) / name;
  fs::create_directories(d);
  return d;
}

std::string quoted(const fs::path& p) { return "'" + p.string() + "'"; }

}  // namespace

TEST(Cli, SynthThenInspectEveryBuiltinJump) {
  const fs::path dir = scratch("synth");
  const Outcome s = run("synth --out " + quoted(dir));
  ASSERT_EQ(s.status, 0) << s.err;
  for (int i = 1; i <= 7; ++i) {
    char name[16];
    std::snprintf(name, sizeof name, "jump%02d.bvh", i);
    const Outcome r = run("inspect --json " + quoted(dir / name));
    ASSERT_EQ(r.status, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    for (const char* key : {"frames", "fps", "joints", "flight_start_frame", "flight_end_frame", "flight_duration_s"})
      EXPECT_TRUE(j.contains(key)) << key;
    EXPECT_EQ(j["fps"].get<double>(), 120.0);
    EXPECT_EQ(j["joints"].get<int>(), 31);
    EXPECT_GT(j["flight_duration_s"].get<double>(), 0.25);
    EXPECT_TRUE(j["takeoff_velocity"].contains("horizontal"));
    EXPECT_TRUE(j["takeoff_velocity"].contains("vertical"));
  }
}

TEST(Cli, InspectReproducesTheCmuManifest) {
  BALLISTIC_REQUIRE_SHARED();
  for (const auto& row : read_tsv(mocap_dir() / "MANIFEST.tsv")) {
    const Outcome r = run("inspect --json " + quoted(mocap_dir() / row.at("file")));
    ASSERT_EQ(r.status, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    SCOPED_TRACE(row.at("file"));
    EXPECT_EQ(j["frames"].get<int>(), std::stoi(row.at("frames")));
    EXPECT_EQ(j["flight_start_frame"].get<int>(), std::stoi(row.at("flight_start_frame")));
    EXPECT_EQ(j["flight_end_frame"].get<int>(), std::stoi(row.at("flight_end_frame")));
    EXPECT_NEAR(j["flight_duration_s"].get<double>(), std::stod(row.at("flight_duration_s")), 1e-3);
    EXPECT_NEAR(j["takeoff_velocity"]["horizontal"].get<double>(), std::stod(row.at("takeoff_root_vh_mps")), 0.01);
    EXPECT_NEAR(j["takeoff_velocity"]["vertical"].get<double>(), std::stod(row.at("takeoff_root_vv_mps")), 0.01);
  }
}

TEST(Cli, PerturbWritesAReadableMotion) {
  const fs::path dir = scratch("perturb");
  ASSERT_EQ(run("synth --out " + quoted(dir)).status, 0);
  const fs::path src = dir / "jump03.bvh";
  
  for (const std::string args : {"--error horizontal --magnitude 0.2", "--error vertical --magnitude -0.1",
                                 "--error gravity --magnitude -12", "--error composite --magnitude 0.1 --vertical 0.1",
                                 "--error gravity --magnitude -7 --fps 30"}) {
    const fs::path out = dir / "out.bvh";
    fs::remove(out);
    const Outcome r = run("perturb " + quoted(src) + " " + args + " --out " + quoted(out));
    ASSERT_EQ(r.status, 0) << args << ": " << r.err;
    const Outcome i = run("inspect --json " + quoted(out));
    ASSERT_EQ(i.status, 0) << args << ": " << i.err;
    const auto j = nlohmann::json::parse(i.out);
    EXPECT_EQ(j["joints"].get<int>(), 31);
    EXPECT_EQ(j["fps"].get<double>(), args.find("--fps 30") != std::string::npos ? 30.0 : 120.0) << args;
  }
  // Same skeleton and channel layout as the input: the HIERARCHY text is identical.
  const fs::path out = dir / "h.bvh";
  ASSERT_EQ(run("perturb " + quoted(src) + " --error horizontal --magnitude 0.3 --out " + quoted(out)).status, 0);
  const auto hierarchy = [](const fs::path& p) {
    std::ifstream in(p);
    std::string text((std::istreambuf_iterator<char>(in)), {});
    return text.substr(0, text.find("MOTION"));
  };
  EXPECT_EQ(hierarchy(out), hierarchy(src));
}

TEST(Cli, BadArgumentsFailCleanlyAndWriteNothing) {
  const fs::path dir = scratch("bad-args");
  ASSERT_EQ(run("synth --out " + quoted(dir)).status, 0);
  const fs::path src = dir / "jump01.bvh", out = dir / "never.bvh";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--error horizontal --magnitude 12", "horizontal error"},
      {"--error gravity --magnitude 9.8", "gravity"},
      {"--error vertical --magnitude -1.9", "flight"},
      {"--error composite --magnitude 0.1", "--vertical"},
      {"--error sideways --magnitude 0.1", "sideways"},
      {"--error horizontal --magnitude abc", "magnitude"},
  };
  for (const auto& [args, fragment] : cases) {
    const Outcome r = run("perturb " + quoted(src) + " " + args + " --out " + quoted(out));
    EXPECT_NE(r.status, 0) << args;
    EXPECT_NE(r.err.find(fragment), std::string::npos) << args << ": " << r.err;
    EXPECT_FALSE(fs::exists(out)) << args;
  }
}

TEST(Cli, MalformedFilesGiveOneLineErrors) {
  const fs::path out = scratch("malformed") / "never.bvh";
  auto rows = read_tsv(test_data_dir() / "malformed" / "CASES.tsv");
  ASSERT_GE(rows.size(), 12u);
  rows.push_back({{"file", "../noflight.bvh"}, {"line", "0"}, {"fragment", "no flight phase"}});
  rows.push_back({{"file", "../does-not-exist.bvh"}, {"line", "0"}, {"fragment", "no such file"}});
  for (const auto& row : rows) {
    const fs::path bad = test_data_dir() / "malformed" / row.at("file");
    for (const std::string& cmd : {"inspect " + quoted(bad),
                                  "perturb " + quoted(bad) + " --error horizontal --magnitude 0.1 --out " + quoted(out)}) {
      const Outcome r = run(cmd);
      EXPECT_EQ(r.status, 1) << cmd << ": " << r.err;
      EXPECT_NE(r.err.find(bad.string()), std::string::npos) << r.err;
      if (row.at("line") != "0") EXPECT_NE(r.err.find(bad.string() + ":" + row.at("line") + ":"), std::string::npos) << r.err;
      EXPECT_NE(r.err.find(row.at("fragment")), std::string::npos) << r.err;
      EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
      EXPECT_FALSE(fs::exists(out));
    }
  }
}

TEST(Cli, StaircaseSimReportsConvergence) {
  const std::string common = " --start 0.9 --steps 0.16,0.08,0.04 --reversals 20 --runs 300 --seed 3 --json"
                             " --observer cumnorm:alpha=0.5,beta=0.2,gamma=0.5,lambda=0.02";
  const Outcome a = run("staircase-sim --rule 3-down-1-up" + common);
  ASSERT_EQ(a.status, 0) << a.err;
  const auto j = nlohmann::json::parse(a.out);
  for (const char* key : {"target_p", "true_level", "mean_estimate", "sd_estimate", "mean_trials", "runs", "trials_per_second"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_NEAR(j["target_p"].get<double>(), 0.793701, 1e-5);
  EXPECT_EQ(j["runs"].get<int>(), 300);
  EXPECT_NEAR(j["mean_estimate"].get<double>(), j["true_level"].get<double>(), 0.04);
  // Both spellings of the rule run the same staircases.
  const Outcome b = run("staircase-sim --rule 1-up-3-down" + common);
  const auto k = nlohmann::json::parse(b.out);
  EXPECT_EQ(j["mean_estimate"], k["mean_estimate"]);
  EXPECT_EQ(j["mean_trials"], k["mean_trials"]);
}

TEST(Cli, StaircaseSimRefusesBadSpecs) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--rule 3-down --start 1 --observer sdt2afc:alpha=0.1", "rule"},
      {"--start 1 --observer gauss:alpha=1", "kind"},
      {"--start 1 --observer cumnorm:alpha=1", "beta"},
      {"--start 1 --steps 0.1,-0.2 --observer sdt2afc:alpha=0.1", "steps"},
      {"--start 1 --steps 0.1,x --observer sdt2afc:alpha=0.1", "--steps"},
      {"--start 5 --max 2 --observer sdt2afc:alpha=0.1", "start"},
      {"--start 1 --step-type cubits --observer sdt2afc:alpha=0.1", "step type"},
  };
  for (const auto& [args, fragment] : cases) {
    const Outcome r = run("staircase-sim " + args);
    EXPECT_NE(r.status, 0) << args;
    EXPECT_NE(r.err.find(fragment), std::string::npos) << args << ": " << r.err;
  }
}
