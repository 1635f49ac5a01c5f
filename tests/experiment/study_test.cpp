// Whole studies through the ballistic program: configs, simulated studies, crash safety, a
// human session driven by synthetic key presses.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <random>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_support.h"

using namespace ballistic::testing;

namespace {

const fs::path kConfigs = test_data_dir() / "configs";

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// Starts the program in the background; returns its pid.
pid_t spawn(const std::vector<std::string>& args) {
  const pid_t pid = fork();
  if (pid == 0) {
    std::vector<char*> argv;
    std::string exe = BALLISTIC_EXE;
    argv.push_back(exe.data());
    std::vector<std::string> copy = args;
    for (auto& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    const int null = ::open("/dev/null", O_WRONLY);
    dup2(null, 1);
    dup2(null, 2);
    execv(exe.c_str(), argv.data());
    _exit(127);
  }
  return pid;
}

fs::path session_log(const fs::path& out, const std::string& study, const std::string& participant) {
  return out / study / participant / "session-001" / "trials.jsonl";
}

}  // namespace

TEST(Study, MalformedConfigsAreRefusedAndNothingIsWritten) {
  const auto rows = read_tsv(kConfigs / "CASES.tsv");
  ASSERT_GE(rows.size(), 10u);
  for (const auto& row : rows) {
    const fs::path cfg = kConfigs / row.at("file");
    const fs::path out = scratch("bad-config") / row.at("file");
    const Outcome r = run("simulate " + quoted(cfg) + " --participants 1 --out " + quoted(out));
    EXPECT_EQ(r.status, 1) << row.at("file");
    EXPECT_NE(r.err.find(cfg.string() + ":"), std::string::npos) << r.err;
    if (row.at("line") != "0") {
      EXPECT_NE(r.err.find(cfg.string() + ":" + row.at("line") + ":"), std::string::npos) << r.err;
    }
    EXPECT_NE(r.err.find(row.at("fragment")), std::string::npos) << row.at("file") << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(fs::exists(out)) << row.at("file");
  }
}

TEST(Study, BadParticipantIdsAreRefused) {
  const fs::path out = scratch("bad-ids") / "out";
  for (const std::string& id : std::vector<std::string>{"../escape", "a b", "x/y", "semi;colon", "dot.dot", std::string(65, 'a')}) {
    const Outcome r = run("run " + quoted(kConfigs / "good.toml") + " --participant '" + id + "' --out " + quoted(out));
    EXPECT_EQ(r.status, 1) << id;
    EXPECT_NE(r.err.find("participant id"), std::string::npos) << id << ": " << r.err;
    EXPECT_FALSE(fs::exists(out)) << id;
  }
}

TEST(Study, SimulatedStudy1RecoversThePlantedThresholds) {
  BALLISTIC_HEAVY_TEST();
  const fs::path dir = scratch("study1");
  const fs::path examples = fs::path(BALLISTIC_SOURCE_DIR) / "examples";
  ASSERT_EQ(run("simulate " + quoted(examples / "study1-acceleration.toml") + " --participants 12 --out " + quoted(dir / "logs")).status, 0);
  const Outcome r = run("report " + quoted(dir / "logs") + " --out " + quoted(dir / "report"));
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(read_file(dir / "report" / "report.json"));
  ASSERT_EQ(j["conditions"].size(), 4u);
  EXPECT_EQ(j["participants"].get<int>(), 12);
  for (const auto& c : j["conditions"]) {
    for (const char* key : {"id", "threshold", "threshold_ci", "n_trials", "paper"}) EXPECT_TRUE(c.contains(key)) << key;
    const double planted = c["planted"].get<double>(), t = c["threshold"].get<double>();
    EXPECT_NEAR(t, planted, 0.15 * std::abs(planted)) << c["id"];
    EXPECT_LE(c["threshold_ci"][0].get<double>(), t);
    EXPECT_GE(c["threshold_ci"][1].get<double>(), t);
  }
  const std::string md = read_file(dir / "report" / "report.md");
  EXPECT_NE(md.find("paper (Table 2)"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "report" / "fits.png"));
  EXPECT_TRUE(fs::exists(dir / "report" / "staircases.png"));
  EXPECT_TRUE(fs::exists(dir / "report" / "trials.csv"));
}

TEST(Study, KillNineAtRandomMomentsThenResumeGivesTheUninterruptedLog) {
  const fs::path dir = scratch("kill");
  const fs::path cfg = kConfigs / "good.toml";
  ASSERT_EQ(run("simulate " + quoted(cfg) + " --participants 1 --out " + quoted(dir / "ref")).status, 0);
  const std::string reference = read_file(session_log(dir / "ref", "tiny", "sim-001"));
  ASSERT_GT(std::count(reference.begin(), reference.end(), '\n'), 100);
  std::mt19937 rng(20261213);
  int kills = 0, attempts = 0;
  while (kills < 20 && attempts < 200) {
    ++attempts;
    const pid_t pid = spawn({"simulate", cfg.string(), "--participants", "1", "--out", (dir / "killed").string(), "--resume"});
    std::this_thread::sleep_for(std::chrono::milliseconds(std::uniform_int_distribution<int>(2, 80)(rng)));
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == 0) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      ++kills;
    } else {
      break;  // it finished before this kill
    }
  }
  EXPECT_GE(kills, 5) << "the session finished too quickly to be killed";
  const Outcome done = run("simulate " + quoted(cfg) + " --participants 1 --out " + quoted(dir / "killed") + " --resume");
  ASSERT_EQ(done.status, 0) << done.err;
  EXPECT_EQ(read_file(session_log(dir / "killed", "tiny", "sim-001")), reference) << "after " << kills << " kills";
  const auto manifest = nlohmann::json::parse(read_file(dir / "killed" / "tiny" / "sim-001" / "session-001" / "manifest.json"));
  EXPECT_EQ(manifest["state"], "complete");
}

TEST(Study, ALogCutAtAnyByteResumesToTheSameLog) {
  const fs::path dir = scratch("torn");
  const fs::path cfg = kConfigs / "good.toml";
  ASSERT_EQ(run("simulate " + quoted(cfg) + " --participants 1 --out " + quoted(dir / "ref")).status, 0);
  const fs::path ref_session = dir / "ref" / "tiny" / "sim-001" / "session-001";
  const std::string reference = read_file(ref_session / "trials.jsonl");
  auto manifest = nlohmann::json::parse(read_file(ref_session / "manifest.json"));
  manifest["state"] = "running";
  std::mt19937 rng(7);
  for (int k = 0; k < 20; ++k) {
    const std::size_t cut = std::uniform_int_distribution<std::size_t>(0, reference.size() - 1)(rng);
    const fs::path session = dir / ("cut" + std::to_string(k)) / "tiny" / "sim-001" / "session-001";
    fs::create_directories(session);
    std::ofstream(session / "manifest.json") << manifest.dump(2);
    std::ofstream(session / "trials.jsonl", std::ios::binary) << reference.substr(0, cut);
    const Outcome r = run("simulate " + quoted(cfg) + " --participants 1 --out " + quoted(dir / ("cut" + std::to_string(k))) + " --resume");
    ASSERT_EQ(r.status, 0) << "cut at " << cut << ": " << r.err;
    EXPECT_EQ(read_file(session / "trials.jsonl"), reference) << "cut at byte " << cut;
    const bool mid_line = cut > 0 && reference[cut - 1] != '\n';
    if (mid_line) {
      EXPECT_NE(r.err.find("cut short"), std::string::npos) << r.err;
    }
  }
}

TEST(Study, AChangedConfigIsRefusedOnResumeUnlessForced) {
  const fs::path dir = scratch("hash");
  ASSERT_EQ(run("simulate " + quoted(kConfigs / "good.toml") + " --participants 1 --out " + quoted(dir)).status, 0);
  fs::path session = dir / "tiny" / "sim-001" / "session-001";
  auto m = nlohmann::json::parse(read_file(session / "manifest.json"));
  m["state"] = "running";
  m["config_hash"] = "0000000000000000";
  std::ofstream(session / "manifest.json") << m.dump(2);
  const Outcome r = run("simulate " + quoted(kConfigs / "good.toml") + " --participants 1 --out " + quoted(dir) + " --resume");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("another config"), std::string::npos) << r.err;
  EXPECT_EQ(run("simulate " + quoted(kConfigs / "good.toml") + " --participants 1 --out " + quoted(dir) + " --resume --force").status, 0);
}

TEST(Study, HumanSessionDrivenBySyntheticKeys) {
  if (!std::getenv("DISPLAY")) {
    if (std::getenv("CI")) FAIL() << "no DISPLAY: run the tests under xvfb-run -a";
    GTEST_SKIP() << "no DISPLAY";
  }
  if (std::system("command -v xdotool >/dev/null") != 0) {
    if (std::getenv("CI")) FAIL() << "xdotool is missing (scripts/setup.sh installs it)";
    GTEST_SKIP() << "no xdotool";
  }
  const fs::path dir = scratch("human");
  const pid_t pid = spawn({"run", (kConfigs / "human.toml").string(), "--participant", "P01", "--out", dir.string()});
  // Press E (and, for the first screen, any key) every 0.3 s until the session ends.
  int status = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (waitpid(pid, &status, WNOHANG) == 0 && std::chrono::steady_clock::now() < deadline) {
    std::system("for w in $(xdotool search --name 'ballistic: human' 2>/dev/null); do xdotool key --window $w e 2>/dev/null; done");
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
  }
  if (waitpid(pid, &status, WNOHANG) == 0) { kill(pid, SIGKILL); waitpid(pid, &status, 0); FAIL() << "the session did not finish"; }
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "status " << status;
  const std::string log = read_file(session_log(dir, "human", "P01"));
  int trials = 0;
  std::istringstream in(log);
  for (std::string line; std::getline(in, line);) {
    const auto j = nlohmann::json::parse(line);
    EXPECT_EQ(j["response"], "error");  // the key that was sent
    EXPECT_TRUE(j["positive"].get<bool>());
    EXPECT_GT(j["reaction_time"].get<double>(), 0.0);
    EXPECT_LT(j["reaction_time"].get<double>(), 5.0);
    ++trials;
  }
  EXPECT_GE(trials, 3);
}
