#include <cmath>
// The `ballistic` program as a user runs it: exit codes, messages, files written or not.
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_support.h"

using namespace ballistic::testing;
namespace fs = std::filesystem;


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
                                 "--error gravity --magnitude -7 --fps 30", "--error lateral --magnitude -0.3"}) {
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
      if (row.at("line") != "0") {
        EXPECT_NE(r.err.find(bad.string() + ":" + row.at("line") + ":"), std::string::npos) << r.err;
      }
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

namespace {
fs::path write_text(const std::string& name, const std::string& text) {
  const fs::path p = scratch("text") / name;
  std::ofstream(p) << text;
  return p;
}
}  // namespace

TEST(Cli, FitPrintsTheJsonFieldsAndAPlot) {
  const fs::path grouped = write_text("grouped.tsv", "level\tk\tn\n0.05\t15\t30\n0.1\t17\t30\n0.15\t21\t30\n0.2\t25\t30\n0.3\t28\t30\n0.4\t29\t30\n0.6\t30\t30\n");
  const fs::path plot = scratch("fit") / "fit.png";
  fs::remove(plot);
  const Outcome r = run("fit " + quoted(grouped) + " --task 2afc --target 0.75 --bootstrap 200 --json --plot " + quoted(plot));
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"alpha", "beta", "lambda", "gamma", "threshold", "threshold_ci", "loglik", "deviance", "converged"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_TRUE(j["converged"].get<bool>());
  EXPECT_EQ(j["gamma"].get<double>(), 0.5);
  const double t = j["threshold"].get<double>();
  EXPECT_LT(j["threshold_ci"][0].get<double>(), t);
  EXPECT_GT(j["threshold_ci"][1].get<double>(), t);
  EXPECT_TRUE(fs::exists(plot));
  EXPECT_GT(fs::file_size(plot), 5000u);
  // Trial-level data: the same counts one row per trial give the same fit.
  std::string trials = "level response\n";
  const int k[] = {15, 17, 21, 25, 28, 29, 30};
  const double lv[] = {0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.6};
  for (int i = 0; i < 7; ++i)
    for (int t2 = 0; t2 < 30; ++t2) trials += std::to_string(lv[i]) + " " + (t2 < k[i] ? "1\n" : "0\n");
  const Outcome r2 = run("fit " + quoted(write_text("trials.tsv", trials)) + " --task 2afc --target 0.75 --bootstrap 200 --json");
  ASSERT_EQ(r2.status, 0) << r2.err;
  EXPECT_NEAR(nlohmann::json::parse(r2.out)["alpha"].get<double>(), j["alpha"].get<double>(), 1e-9);
}

// `fit --family gumbel` on counts of 10,000 trials per level drawn exactly from a 2AFC Gumbel
// (alpha 0.2, beta 0.05, no lapses) gives its parameters back, and the threshold at 75 % where
// the closed form puts it: alpha + beta log(-log(1 - 0.5)).
TEST(Cli, FitTakesTheGumbelFamily) {
  std::string text = "level k n\n";
  for (double x : {0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.4}) {
    const double p = 0.5 + 0.5 * (1 - std::exp(-std::exp((x - 0.2) / 0.05)));
    text += std::to_string(x) + " " + std::to_string(std::lround(10000 * p)) + " 10000\n";
  }
  const Outcome r = run("fit " + quoted(write_text("gumbel.tsv", text)) + " --task 2afc --family gumbel --target 0.75 --bootstrap 10 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["family"], "gumbel");
  EXPECT_NEAR(j["alpha"].get<double>(), 0.2, 0.002);
  EXPECT_NEAR(j["beta"].get<double>(), 0.05, 0.001);
  EXPECT_NEAR(j["threshold"].get<double>(), 0.2 + 0.05 * std::log(std::log(2.0)), 0.002);
}

TEST(Cli, FitRefusesBadData) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"level\tk\tn\n0.1\t3\t5\n0.2\tx\t5\n", ":3: k 'x' is not a number"},
      {"level\tk\tn\n0.1\t-1\t5\n0.2\t3\t5\n", ":2: k must lie between 0 and n"},
      {"level\tk\tn\n0.1\t1\t0\n0.2\t3\t5\n", ":2: n must be positive"},
      {"level\tk\tn\n0.1\t1\t5\n", "two distinct levels"},
      {"level\tk\n0.1\t1\n", ":1: the header"},
      {"level response\n0.1 2\n", "response must be 0 or 1"},
      {"", "empty file"},
      {"level\tk\tn\n0.1\t1\t5\t7\n", "expected 3 columns"},
      {"level\tk\tn\n", "no data rows"},
      {"level\tk\tn\n0.1\t3.5\t5\n0.2\t3\t5\n", ":2: k '3.5' must be a whole number"},
      {"level\tk\tn\n0.1\t3\t5.5\n0.2\t3\t5\n", ":2: n '5.5' must be a whole number"},
      {"level\tk\tn\n1e308\t3\t5\n0.2\t3\t5\n", ":2: level 1e308 must lie in [-1e6, 1e6]"},
  };
  int i = 0;
  for (const auto& [text, fragment] : cases) {
    const fs::path p = write_text("bad" + std::to_string(i++) + ".tsv", text);
    const Outcome r = run("fit " + quoted(p) + " --task 2afc --bootstrap 20");
    EXPECT_EQ(r.status, 1) << text;
    EXPECT_NE(r.err.find(fragment), std::string::npos) << text << " -> " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  // All correct at every level: a bounded answer, not NaN.
  const Outcome r = run("fit " + quoted(write_text("all.tsv", "level k n\n0.1 20 20\n0.2 20 20\n0.3 20 20\n")) +
                        " --task 2afc --bootstrap 50 --json");
  if (r.status == 0) {
    EXPECT_EQ(r.out.find("NaN"), std::string::npos);
  } else {
    EXPECT_NE(r.err.find("threshold"), std::string::npos) << r.err;
  }
}

TEST(Cli, MetricPassesBuiltinsAndFlagsPerturbations) {
  const fs::path dir = scratch("metric");
  ASSERT_EQ(run("synth --out " + quoted(dir)).status, 0);
  const Outcome ok = run("metric --json " + quoted(dir / "jump02.bvh"));
  ASSERT_EQ(ok.status, 0) << ok.err;
  const auto j = nlohmann::json::parse(ok.out);
  for (const char* key : {"g_eff", "h_err_min", "h_err_max", "v_err_min", "v_err_max", "composite_max", "pass"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_TRUE(j["pass"].get<bool>());
  const fs::path g = dir / "g.bvh";
  ASSERT_EQ(run("perturb " + quoted(dir / "jump02.bvh") + " --error gravity --magnitude -13 --deseam after-landing --out " + quoted(g)).status, 0);
  const Outcome bad = run("metric --json " + quoted(g) + " --plot " + quoted(dir / "g.png") + " --source " + quoted(dir / "jump02.bvh"));
  ASSERT_EQ(bad.status, 0) << bad.err;  // failing the metric is not an error
  const auto k = nlohmann::json::parse(bad.out);
  EXPECT_FALSE(k["pass"].get<bool>());
  EXPECT_NEAR(k["g_eff"].get<double>(), -13.0, 0.39);
  EXPECT_TRUE(fs::exists(dir / "g.png"));
  // Bad input: a missing file, a bad thresholds file.
  EXPECT_EQ(run("metric " + quoted(dir / "none.bvh")).status, 1);
  const Outcome t = run("metric " + quoted(g) + " --thresholds " + quoted(write_text("t.tsv", "name\tvalue\nwindow\tfast\n")));
  EXPECT_EQ(t.status, 1);
  EXPECT_NE(t.err.find("t.tsv:2:"), std::string::npos) << t.err;
}

TEST(Cli, RenderWritesPngsForBuiltinAndCmuJumpsInBothModes) {
  if (!std::getenv("DISPLAY")) {
    if (std::getenv("CI")) FAIL() << "no DISPLAY: run the tests under xvfb-run -a";
    GTEST_SKIP() << "no DISPLAY";
  }
  const fs::path dir = scratch("render");
  ASSERT_EQ(run("synth --out " + quoted(dir)).status, 0);
  std::vector<fs::path> inputs = {dir / "jump05.bvh"};
  if (have_shared()) inputs.push_back(mocap_dir() / "cmu_01_01_jump06.bvh");
  else if (std::getenv("CI")) FAIL() << "CI needs the shared CMU clips";
  int i = 0;
  for (const fs::path& in : inputs)
    for (const std::string mode : {"", " --sphere"})
      for (const std::string what : {" --frame 150", " --contact-sheet 6"}) {
        const fs::path out = dir / ("r" + std::to_string(i++) + ".png");
        const Outcome r = run("render " + quoted(in) + " --out " + quoted(out) + mode + what + " --width 480 --height 270");
        ASSERT_EQ(r.status, 0) << in << mode << what << ": " << r.err;
        ASSERT_TRUE(fs::exists(out));
        std::ifstream png(out, std::ios::binary);
        char magic[8] = {};
        png.read(magic, 8);
        EXPECT_EQ(std::string(magic + 1, 3), "PNG");
        EXPECT_GT(fs::file_size(out), 3000u);
      }
}

TEST(Cli, RenderRefusesBadInputAndWritesNothing) {
  const fs::path dir = scratch("render-bad");
  ASSERT_EQ(run("synth --out " + quoted(dir)).status, 0);
  const fs::path out = dir / "never.png";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {quoted(dir / "missing.bvh"), "no such file"},
      {quoted(test_data_dir() / "malformed" / "non_numeric.bvh"), ":20:"},
      {quoted(dir / "jump01.bvh") + " --width 0", "--width"},
      {quoted(dir / "jump01.bvh") + " --height -5", "--height"},
      {quoted(dir / "jump01.bvh") + " --frame 100000", "past the last frame"},
  };
  for (const auto& [args, fragment] : cases) {
    const Outcome r = run("render " + args + " --out " + quoted(out));
    EXPECT_EQ(r.status, 1) << args;
    EXPECT_NE(r.err.find(fragment), std::string::npos) << args << ": " << r.err;
    EXPECT_FALSE(fs::exists(out)) << args;
  }
}
