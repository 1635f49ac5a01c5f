// Whole studies through the ballistic program: configs, simulated studies, crash safety, a
// human session driven by synthetic key presses.
#include <fcntl.h>
#include <sys/file.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <atomic>
#include <map>
#include <chrono>
#include <functional>
#include <random>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_support.h"

using namespace ballistic::testing;

namespace {

const fs::path kConfigs = test_data_dir() / "configs";

using ballistic::testing::read_file;

// Starts the program in the background, its output to /dev/null; returns its pid. `stopped`:
// it stops itself (SIGSTOP) before it runs a single instruction of its own, and step() lets it
// run a moment and stops it again, so that a test watching a child's output bounds how far it
// gets between two looks, whatever the machine's speed or load.
pid_t spawn(const std::vector<std::string>& args, bool stopped = false) {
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
    if (stopped) ::raise(SIGSTOP);
    execv(exe.c_str(), argv.data());
    _exit(127);
  }
  int status = 0;
  if (stopped) waitpid(pid, &status, WUNTRACED);  // stopped before exec
  return pid;
}

// Lets a stopped child run for about `slice` and stops it again. False: it exited meanwhile
// (its status in `status`).
bool step(pid_t pid, int& status, std::chrono::microseconds slice = std::chrono::microseconds(300)) {
  kill(pid, SIGCONT);
  std::this_thread::sleep_for(slice);
  kill(pid, SIGSTOP);
  waitpid(pid, &status, WUNTRACED);
  return WIFSTOPPED(status);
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
  for (const std::string& id : std::vector<std::string>{"../escape", "a b", "x/y", "semi;colon", "dot.dot", std::string(65, 'a'), "--help", "-x", "_p"}) {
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
    const double lo = c["threshold_ci"][0].get<double>(), hi = c["threshold_ci"][1].get<double>();
    // One study recovers the planted threshold within its own uncertainty: inside its 95 %
    // interval widened by half its width either side (about 4 standard errors). Between
    // studies, V_decel's estimate spreads by 16 % of its value (check-design), so a fixed
    // share would test the seed.
    EXPECT_GE(planted, lo - (hi - lo) / 2) << c["id"];
    EXPECT_LE(planted, hi + (hi - lo) / 2) << c["id"];
    EXPECT_LT(hi - lo, std::abs(planted)) << c["id"];  // and that uncertainty is a study's, not a guess's
    EXPECT_LE(lo, t);
    EXPECT_GE(hi, t);
    // The model is one of the five, and the pooled threshold is the threshold.
    const std::string family = c["family"];
    EXPECT_TRUE(family == "sdt" || family == "sdt-linear" || family == "cumnorm" || family == "logistic" || family == "weibull") << family;
    EXPECT_EQ(c["pooled"], c["threshold"]);
    // The group is the participants' own thresholds averaged, those of flagged fits (at a slope
    // bound, say) left out: mean, standard error and the t interval recomputed here from
    // per_participant (t at 97.5 % for 11 degrees of freedom).
    ASSERT_EQ(c["per_participant"].size(), 12u);
    std::vector<double> own;
    for (const auto& p : c["per_participant"]) {
      if (p["threshold"].is_null() || !p["flags"].empty()) continue;
      own.push_back(p["threshold"].get<double>());
      EXPECT_LE(p["threshold_ci"][0].get<double>(), own.back()) << c["id"];
      EXPECT_GE(p["threshold_ci"][1].get<double>(), own.back()) << c["id"];
      EXPECT_GT(p["n_trials"].get<int>(), 100) << c["id"];
    }
    ASSERT_EQ(c["group_n"].get<int>(), static_cast<int>(own.size()));
    ASSERT_GE(own.size(), 10u) << c["id"];
    double mean = 0, ss = 0;
    for (double v : own) mean += v;
    mean /= own.size();
    for (double v : own) ss += (v - mean) * (v - mean);
    const double sem = std::sqrt(ss / (own.size() - 1) / own.size());
    EXPECT_NEAR(c["group_mean"].get<double>(), mean, 1e-12);
    EXPECT_NEAR(c["group_sem"].get<double>(), sem, 1e-12);
    if (own.size() == 12) {
      EXPECT_NEAR(c["group_ci"][0].get<double>(), mean - 2.2009852 * sem, 1e-5 * sem + 1e-12);
      EXPECT_NEAR(c["group_ci"][1].get<double>(), mean + 2.2009852 * sem, 1e-5 * sem + 1e-12);
    }
    // The group recovers the planted threshold within its own uncertainty, like the pooled fit.
    const double glo = c["group_ci"][0].get<double>(), ghi = c["group_ci"][1].get<double>();
    EXPECT_GE(planted, glo - (ghi - glo) / 2) << c["id"];
    EXPECT_LE(planted, ghi + (ghi - glo) / 2) << c["id"];
    // The group threshold (one line for all, each participant's criterion): inside its jackknife
    // interval, which is threshold +- t(0.975, 11) se; its design's standard error is of the
    // same size (it leaves out only the differences between participants' sensitivities).
    EXPECT_EQ(c["group_family"], "sdt-linear");
    const double g = c["group_threshold"].get<double>(), se = c["group_se"].get<double>();
    const double tlo = c["group_threshold_ci"][0].get<double>(), thi = c["group_threshold_ci"][1].get<double>();
    EXPECT_NEAR(tlo, g - 2.2009852 * se, 1e-5 * se) << c["id"];
    EXPECT_NEAR(thi, g + 2.2009852 * se, 1e-5 * se) << c["id"];
    EXPECT_GE(planted, tlo - (thi - tlo) / 2) << c["id"];
    EXPECT_LE(planted, thi + (thi - tlo) / 2) << c["id"];
    const double design = c["group_design_se"].get<double>();
    EXPECT_GT(design, se / 2) << c["id"];
    EXPECT_LT(design, se * 2) << c["id"];
  }
  const std::string md = read_file(dir / "report" / "report.md");
  EXPECT_NE(md.find("paper (Table 2)"), std::string::npos);
  EXPECT_NE(md.find("mean ± s.e. (n)"), std::string::npos);
  EXPECT_NE(md.find("Against the planted thresholds"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "report" / "fits.png"));
  // Every participant's staircases as small multiples: a 170 px row per session below a 28 px
  // strip for the legend (one row of entries), a 300 px column per staircase (the PNG's IHDR
  // holds width and height, big-endian, at bytes 16 and 20).
  const std::string png = read_file(dir / "report" / "staircases.png");
  ASSERT_GT(png.size(), 24u);
  const auto be32 = [&](std::size_t at) {
    return (static_cast<unsigned>(static_cast<unsigned char>(png[at])) << 24) | (static_cast<unsigned char>(png[at + 1]) << 16) |
           (static_cast<unsigned char>(png[at + 2]) << 8) | static_cast<unsigned char>(png[at + 3]);
  };
  EXPECT_EQ(be32(16), 4u * 300u);
  EXPECT_EQ(be32(20), 28u + 12u * 170u);
  EXPECT_TRUE(fs::exists(dir / "report" / "trials.csv"));
}

namespace {

// Each kill lands after the log has trials and before the session ends: the killed log is a
// strict, non-empty part of the uninterrupted one, and resuming completes it to the same bytes.
// The study `config` (named `study`) is made five times longer, so that kills land inside it.
void expect_kills_resume_to_the_uninterrupted_log(const std::string& name, const fs::path& config, const std::string& study) {
  const fs::path dir = scratch(name);
  std::string text = read_file(config);
  for (std::size_t at; (at = text.find("trials = 60")) != std::string::npos;) text.replace(at, 11, "trials = 300");
  const fs::path cfg = dir / "long.toml";
  fs::create_directories(dir);
  std::ofstream(cfg) << text;
  ASSERT_EQ(run("simulate " + quoted(cfg) + " --participants 1 --out " + quoted(dir / "ref")).status, 0);
  const std::string reference = read_file(session_log(dir / "ref", study, "sim-001"));
  const auto lines = [](const std::string& text) { return std::count(text.begin(), text.end(), '\n'); };
  ASSERT_GT(lines(reference), 500);
  const fs::path log = session_log(dir / "killed", study, "sim-001");
  std::mt19937 rng(20261213);
  int partial_kills = 0;
  for (int attempt = 0; attempt < 200 && partial_kills < 8; ++attempt) {
    const auto before = lines(read_file(log));
    // Run in short steps until this run has logged a random number (1-40) of trials of its own,
    // then killed: kill points follow the log, not the clock, and a step is too short for the
    // run to reach the session's end unseen.
    // (A run that still got to the end unseen, the machine being busy, is undone and tried again.)
    fs::remove_all(dir / "before");
    if (fs::exists(dir / "killed")) fs::copy(dir / "killed", dir / "before", fs::copy_options::recursive);
    const pid_t pid = spawn({"simulate", cfg.string(), "--participants", "1", "--out", (dir / "killed").string(), "--resume"}, true);
    const auto target = before + std::uniform_int_distribution<int>(1, 40)(rng);
    int status = 0;
    bool exited = false;
    for (int i = 0; i < 400000 && lines(read_file(log)) < target; ++i)
      if (!step(pid, status)) { exited = true; break; }
    if (exited && before + 40 < lines(reference)) {  // it ran far past its kill point: undo it
      fs::remove_all(dir / "killed");
      if (fs::exists(dir / "before")) fs::copy(dir / "before", dir / "killed", fs::copy_options::recursive);
      continue;
    }
    if (exited) break;  // it finished before this kill, near the session's end: the log is complete
    kill(pid, SIGKILL);
    waitpid(pid, &status, 0);
    const std::string killed = read_file(log);
    if (lines(killed) >= lines(reference)) break;  // the kill came after the last trial
    ASSERT_GT(lines(killed), before) << "the kill came before this run logged a trial";
    const std::size_t whole = killed.rfind('\n') + 1;  // up to a torn last line
    ASSERT_EQ(reference.compare(0, whole, killed, 0, whole), 0) << "the killed log is not a part of the uninterrupted one";
    ++partial_kills;
  }
  EXPECT_GE(partial_kills, 3) << "too few kills landed inside the session";
  std::printf("%d kills landed inside the session\n", partial_kills);
  const Outcome done = run("simulate " + quoted(cfg) + " --participants 1 --out " + quoted(dir / "killed") + " --resume");
  ASSERT_EQ(done.status, 0) << done.err;
  EXPECT_EQ(read_file(log), reference) << "after " << partial_kills << " kills";
  const auto manifest = nlohmann::json::parse(read_file(dir / "killed" / study / "sim-001" / "session-001" / "manifest.json"));
  EXPECT_EQ(manifest["state"], "complete");
}

}  // namespace

TEST(Study, KillNineAtRandomMomentsThenResumeGivesTheUninterruptedLog) {
  expect_kills_resume_to_the_uninterrupted_log("kill", kConfigs / "good.toml", "tiny");
}

// 2AFC with a different source in the interval without the error, and gravity levels from each
// source: both are planned again, drawn for drawn, when a killed session resumes.
TEST(Study, DifferentSourcesAndSourceGravitySurviveKillNine) {
  expect_kills_resume_to_the_uninterrupted_log("kill-two", kConfigs / "two_sources.toml", "two");
}

// QUEST+ conditions (method = "quest+"): the same under kill -9 and --resume, and the report
// gives their thresholds as for staircases.
TEST(Study, QuestPlusConditionsSurviveKillNineAndReport) {
  expect_kills_resume_to_the_uninterrupted_log("kill-quest", kConfigs / "quest.toml", "quest");
  const fs::path dir = scratch("quest-report");
  ASSERT_EQ(run("simulate " + quoted(kConfigs / "quest.toml") + " --participants 3 --out " + quoted(dir / "out")).status, 0);
  const Outcome r = run("report " + quoted(dir / "out" / "quest") + " --out " + quoted(dir / "report") + " --bootstrap 50");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto report = nlohmann::json::parse(read_file(dir / "report" / "report.json"));
  ASSERT_EQ(report["conditions"].size(), 2u);
  for (const auto& c : report["conditions"]) {
    ASSERT_TRUE(c["threshold"].is_number()) << c;
    EXPECT_EQ(c["n_trials"], 3 * 60) << c["id"];
    EXPECT_LE(c["threshold_ci"][0].get<double>(), c["threshold"].get<double>());
    EXPECT_GE(c["threshold_ci"][1].get<double>(), c["threshold"].get<double>());
  }
  // The levels are QUEST+'s: grid stimuli, several of them, catch trials at 0.
  std::set<double> levels;
  std::istringstream log(read_file(session_log(dir / "out", "quest", "sim-001")));
  for (std::string line; std::getline(log, line);) {
    const auto j = nlohmann::json::parse(line);
    if (j["kind"] == "test" && j["condition"] == "H_accel") levels.insert(j["level"].get<double>());
  }
  EXPECT_GE(levels.size(), 4u);
  for (double l : levels) EXPECT_NEAR(l * 20, std::round(l * 20), 1e-9) << l;  // 0, 0.05, ..., 1
}

namespace {

std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

std::string join_lines(const std::vector<std::string>& lines) {
  std::string out;
  for (const auto& l : lines) out += l + "\n";
  return out;
}

// A complete one-participant session of good.toml under DIR, and its session folder.
fs::path complete_session(const fs::path& dir) {
  EXPECT_EQ(run("simulate " + quoted(kConfigs / "good.toml") + " --participants 1 --out " + quoted(dir)).status, 0);
  return dir / "tiny" / "sim-001" / "session-001";
}

}  // namespace

// A log changed after the session: cut, a record altered, removed or swapped, or a manifest
// whose count disagrees. report, --resume and verify each name the file and the line; nothing is
// changed; report --force uses what verifies and says what it left out.
TEST(Study, DamagedSessionsAreRefusedNamingFileAndLine) {
  struct Case {
    const char* name;
    std::function<void(std::vector<std::string>&, nlohmann::json&)> damage;
    int line;  // the line the messages name
  };
  const std::vector<Case> cases = {
      {"cut", [](std::vector<std::string>& lines, nlohmann::json&) { lines.resize(lines.size() / 2); }, -1},
      {"changed", [](std::vector<std::string>& lines, nlohmann::json&) {
         std::string& l = lines[40];
         const std::size_t at = l.find("\"level\":") + 8;
         const std::size_t end = l.find(',', at);
         l.replace(at, end - at, std::to_string(std::stod(l.substr(at, end - at)) + 0.01));
       }, 41},
      {"removed", [](std::vector<std::string>& lines, nlohmann::json&) { lines.erase(lines.begin() + 30); }, 31},
      {"swapped", [](std::vector<std::string>& lines, nlohmann::json&) { std::swap(lines[20], lines[21]); }, 21},
      {"manifest", [](std::vector<std::string>&, nlohmann::json& manifest) { manifest["trials"] = manifest["trials"].get<int>() + 1; }, -2},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const fs::path dir = scratch(std::string("damaged-") + c.name);
    const fs::path session = complete_session(dir / "logs");
    std::vector<std::string> lines = split_lines(read_file(session / "trials.jsonl"));
    const int total = static_cast<int>(lines.size());
    auto manifest = nlohmann::json::parse(read_file(session / "manifest.json"));
    c.damage(lines, manifest);
    std::ofstream(session / "trials.jsonl", std::ios::binary) << join_lines(lines);
    std::ofstream(session / "manifest.json") << manifest.dump(2);
    const int line = c.line == -1 ? total / 2 + 1 : c.line == -2 ? total + 1 : c.line;
    const std::string where = (session / "trials.jsonl").string() + ":" + std::to_string(line) + ":";
    const std::string damaged_log = read_file(session / "trials.jsonl");

    const Outcome report = run("report " + quoted(dir / "logs") + " --out " + quoted(dir / "report") + " --bootstrap 20");
    EXPECT_EQ(report.status, 1);
    EXPECT_NE(report.err.find(where), std::string::npos) << report.err;
    EXPECT_NE(report.err.find("--force"), std::string::npos) << report.err;
    EXPECT_FALSE(fs::exists(dir / "report" / "report.md"));
    const Outcome resume = run("simulate " + quoted(kConfigs / "good.toml") + " --participants 1 --out " + quoted(dir / "logs") + " --resume");
    EXPECT_EQ(resume.status, 1);
    EXPECT_NE(resume.err.find(where), std::string::npos) << resume.err;
    EXPECT_EQ(read_file(session / "trials.jsonl"), damaged_log) << "a refused resume changed the log";
    const Outcome verify = run("verify " + quoted(dir / "logs"));
    EXPECT_EQ(verify.status, 1);
    EXPECT_NE(verify.out.find("DAMAGED"), std::string::npos) << verify.out;
    EXPECT_NE(verify.out.find(where), std::string::npos) << verify.out;

    const Outcome forced = run("report " + quoted(dir / "logs") + " --out " + quoted(dir / "report") + " --bootstrap 20 --force");
    ASSERT_EQ(forced.status, 0) << forced.err;
    const std::string md = read_file(dir / "report" / "report.md");
    EXPECT_NE(md.find("Left out"), std::string::npos);
    EXPECT_NE(md.find(where), std::string::npos);
    const auto json = nlohmann::json::parse(read_file(dir / "report" / "report.json"));
    ASSERT_EQ(json["left_out"].size(), 1u);
    EXPECT_GE(json["left_out"][0]["left_out"].get<int>(), 1);
  }
}

// A forced resume keeps what verifies, saves the damaged log beside it, and completes the
// session to the uninterrupted log.
TEST(Study, AForcedResumeRepairsADamagedLog) {
  const fs::path dir = scratch("repair");
  const fs::path session = complete_session(dir);
  const std::string reference = read_file(session / "trials.jsonl");
  std::vector<std::string> lines = split_lines(reference);
  lines.erase(lines.begin() + 50);
  std::ofstream(session / "trials.jsonl", std::ios::binary) << join_lines(lines);
  const Outcome r = run("simulate " + quoted(kConfigs / "good.toml") + " --participants 1 --out " + quoted(dir) + " --resume --force");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(read_file(session / "trials.jsonl"), reference);
  EXPECT_TRUE(fs::exists(session / "trials.jsonl.damaged-1"));
  const auto manifest = nlohmann::json::parse(read_file(session / "manifest.json"));
  ASSERT_EQ(manifest["repairs"].size(), 1u);
  EXPECT_NE(manifest["repairs"][0].get<std::string>().find(":51:"), std::string::npos) << manifest["repairs"][0];
  EXPECT_EQ(run("verify " + quoted(dir)).status, 0);
}

// One writer per session: while another process holds the session's lock, --resume is refused
// naming it; a lock left by a dead process is no obstacle; of two resumes at once one is
// refused, and the log ends as the uninterrupted run's.
TEST(Study, OneWriterPerSession) {
  const fs::path dir = scratch("lock");
  const fs::path ref = complete_session(dir / "ref");
  const std::string reference = read_file(ref / "trials.jsonl");
  auto manifest = nlohmann::json::parse(read_file(ref / "manifest.json"));
  manifest["state"] = "running";
  const std::vector<std::string> lines = split_lines(reference);
  const auto interrupted = [&](const fs::path& out) {
    const fs::path session = out / "tiny" / "sim-001" / "session-001";
    fs::create_directories(session);
    std::ofstream(session / "manifest.json") << manifest.dump(2);
    std::ofstream(session / "trials.jsonl", std::ios::binary)
        << join_lines(std::vector<std::string>(lines.begin(), lines.begin() + lines.size() / 3));
    return session;
  };
  const std::string resume = "simulate " + quoted(kConfigs / "good.toml") + " --participants 1 --resume --out ";

  // The lock is on the session folder itself: held by this test, the resume is refused naming
  // the holder; a deleted lock file lets no second writer in.
  const fs::path held = interrupted(dir / "held");
  {
    const int fd = ::open(held.c_str(), O_RDONLY | O_DIRECTORY);
    ASSERT_GE(fd, 0);
    ASSERT_EQ(flock(fd, LOCK_EX | LOCK_NB), 0);
    std::ofstream(held / "lock") << ::getpid() << "\n";
    const Outcome refused = run(resume + quoted(dir / "held"));
    EXPECT_EQ(refused.status, 1);
    EXPECT_NE(refused.err.find("in use by process " + std::to_string(::getpid())), std::string::npos) << refused.err;
    fs::remove(held / "lock");
    const Outcome no_file = run(resume + quoted(dir / "held"));
    EXPECT_EQ(no_file.status, 1);
    EXPECT_NE(no_file.err.find("in use by process"), std::string::npos) << no_file.err;
    ::close(fd);
  }
  // The lock file stays, naming a process that holds nothing: the next run takes it over.
  std::ofstream(held / "lock") << "1\n";
  const Outcome after = run(resume + quoted(dir / "held"));
  ASSERT_EQ(after.status, 0) << after.err;
  EXPECT_EQ(read_file(held / "trials.jsonl"), reference);

  // Two programs on one session. The first is a person's session waiting at its welcome screen
  // (it holds the lock from before that screen until it ends); the second, a resume of it, is
  // refused naming it and writes nothing.
  if (!std::getenv("DISPLAY")) {
    if (std::getenv("CI")) FAIL() << "no DISPLAY: run the tests under xvfb-run -a";
    GTEST_SKIP() << "no DISPLAY";
  }
  const fs::path raced = dir / "raced";
  const fs::path session = raced / "human" / "P02" / "session-001";
  const pid_t first = spawn({"run", (kConfigs / "human.toml").string(), "--participant", "P02", "--out", raced.string()});
  struct Reaper {  // a failed assertion must not leave a waiting process behind
    pid_t pid;
    ~Reaper() {
      if (pid > 0) { kill(pid, SIGKILL); waitpid(pid, nullptr, 0); }
    }
  } reaper{first};
  const std::string holder = std::to_string(first) + "\n";
  for (int i = 0; i < 240000 && read_file(session / "lock") != holder; ++i) {
    ASSERT_EQ(waitpid(first, nullptr, WNOHANG), 0) << "the first session ended before it took the lock";
    std::this_thread::sleep_for(std::chrono::microseconds(250));
  }
  ASSERT_EQ(read_file(session / "lock"), holder) << "the first session never took the lock";
  const Outcome second = run("run " + quoted(kConfigs / "human.toml") + " --participant P02 --resume --out " + quoted(raced));
  EXPECT_EQ(second.status, 1);
  EXPECT_NE(second.err.find("in use by process " + std::to_string(first)), std::string::npos) << second.err;
  EXPECT_EQ(read_file(session / "trials.jsonl"), "") << "the refused resume wrote to the log";
  EXPECT_EQ(read_file(session / "lock"), holder);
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

// A forced resume under a config whose gravity levels are measured from elsewhere plans other
// stimuli: the log is refused at its first gravity trial, never continued with the other kind.
// (Captured jumps: the built-in ones fall at -9.80 m/s^2, where the two kinds of level agree.)
TEST(Study, AForcedResumeUnderOtherGravityLevelsIsRefused) {
  BALLISTIC_REQUIRE_SHARED();
  const fs::path dir = scratch("gravity-levels");
  std::string text = read_file(kConfigs / "two_sources.toml");
  const auto clip = [](int i) { return (ballistic::testing::mocap_dir() / ("cmu_01_01_jump0" + std::to_string(i) + ".bvh")).string(); };
  text.replace(text.find("builtin = [1, 2, 3]"), 19, "files = [\"" + clip(1) + "\", \"" + clip(2) + "\"]");
  const fs::path captured = dir / "captured.toml";
  std::ofstream(captured) << text;
  ASSERT_EQ(run("simulate " + quoted(captured) + " --participants 1 --out " + quoted(dir)).status, 0);
  const fs::path session = dir / "two" / "sim-001" / "session-001";
  auto m = nlohmann::json::parse(read_file(session / "manifest.json"));
  m["state"] = "running";
  std::ofstream(session / "manifest.json") << m.dump(2);
  text.replace(text.find("\"from-source\""), 13, "\"constant\"");
  const fs::path other = dir / "constant.toml";
  std::ofstream(other) << text;
  const Outcome r = run("simulate " + quoted(other) + " --participants 1 --out " + quoted(dir) + " --resume --force");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("does not replay under this config"), std::string::npos) << r.err;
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

// A display that cannot show the study's content rate (25 Hz held on a 60 Hz refresh plays at
// 30 Hz) is refused with timing_check = "refuse", before anything is shown or written.
TEST(Study, ADisplayThatCannotShowTheContentRateIsRefused) {
  if (!std::getenv("DISPLAY")) {
    if (std::getenv("CI")) FAIL() << "no DISPLAY: run the tests under xvfb-run -a";
    GTEST_SKIP() << "no DISPLAY";
  }
  const fs::path dir = scratch("uneven");
  const Outcome r = run("run " + quoted(kConfigs / "human_uneven_rate.toml") + " --participant P01 --out " + quoted(dir));
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("25.0 Hz content would be shown at 30.0 Hz"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(dir / "human-uneven")) << "nothing is written";
}

namespace {
// Every file under a folder with its contents: what a refused command must leave as it was.
std::map<std::string, std::string> snapshot(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    files[fs::relative(e.path(), dir).string()] = e.is_regular_file() ? read_file(e.path()) : std::string("<dir>");
  return files;
}
}  // namespace

TEST(Study, AnExistingParticipantIsRefusedWithoutResumeAndNothingIsWritten) {
  const fs::path dir = scratch("again");
  const std::string cfg = quoted(kConfigs / "good.toml");
  ASSERT_EQ(run("simulate " + cfg + " --participants 1 --out " + quoted(dir)).status, 0);
  const auto before = snapshot(dir);

  const Outcome again = run("simulate " + cfg + " --participants 1 --out " + quoted(dir));
  EXPECT_EQ(again.status, 1);
  EXPECT_NE(again.err.find("participant sim-001 of study tiny already has sessions in"), std::string::npos) << again.err;
  EXPECT_NE(again.err.find("session-001 (complete)"), std::string::npos) << again.err;
  EXPECT_NE(again.err.find("--resume continues the latest, --new-session starts session-002"), std::string::npos) << again.err;
  EXPECT_EQ(std::count(again.err.begin(), again.err.end(), '\n'), 1) << again.err;
  EXPECT_EQ(snapshot(dir), before);

  // A person's session is refused the same way, before any window opens: without a display.
  const char* display = std::getenv("DISPLAY");
  const std::string saved = display ? display : "";
  ::unsetenv("DISPLAY");
  const Outcome person = run("run " + cfg + " --participant sim-001 --out " + quoted(dir));
  // So is a resume of a complete session, or of one run with another config.
  const Outcome finished = run("run " + cfg + " --participant sim-001 --resume --out " + quoted(dir));
  const fs::path changed = dir.parent_path() / (dir.filename().string() + "-changed.toml");
  std::ofstream(changed) << read_file(kConfigs / "good.toml") << "\n# changed\n";
  const Outcome other = run("run " + quoted(changed) + " --participant sim-001 --resume --out " + quoted(dir));
  if (!saved.empty()) ::setenv("DISPLAY", saved.c_str(), 1);
  EXPECT_EQ(person.status, 1);
  EXPECT_NE(person.err.find("already has sessions"), std::string::npos) << person.err;
  EXPECT_EQ(finished.status, 1);
  EXPECT_NE(finished.err.find("session-001 is complete"), std::string::npos) << finished.err;
  EXPECT_NE(finished.err.find("--new-session starts session-002"), std::string::npos) << finished.err;
  EXPECT_EQ(other.status, 1);
  EXPECT_NE(other.err.find("was run with another config"), std::string::npos) << other.err;
  EXPECT_EQ(snapshot(dir), before);

  EXPECT_NE(run("simulate " + cfg + " --participants 1 --resume --new-session --out " + quoted(dir)).status, 0);  // one or the other
  EXPECT_EQ(snapshot(dir), before);
  ASSERT_EQ(run("simulate " + cfg + " --participants 1 --new-session --out " + quoted(dir)).status, 0);
  EXPECT_TRUE(fs::exists(dir / "tiny" / "sim-001" / "session-002" / "manifest.json"));
  EXPECT_EQ(read_file(dir / "tiny" / "sim-001" / "session-002" / "trials.jsonl"),
            read_file(dir / "tiny" / "sim-001" / "session-001" / "trials.jsonl"));  // the same participant, the same draws
}

// check-design: simulated studies of study 1, a table and JSON with each condition's bias,
// spread and coverage against the planted threshold; an impossible tolerance fails naming the
// condition.
TEST(Study, CheckDesignSummarisesSimulatedStudiesAndEnforcesTolerances) {
  const fs::path study1 = fs::path(BALLISTIC_SOURCE_DIR) / "examples" / "study1-acceleration.toml";
  const Outcome table = run("check-design " + quoted(study1) + " --studies 6 --participants 3 --bootstrap 50");
  ASSERT_EQ(table.status, 0) << table.err;
  EXPECT_NE(table.out.find("6 studies of 3 participants"), std::string::npos) << table.out;
  for (const char* id : {"H_accel", "H_decel", "V_accel", "V_decel"}) EXPECT_NE(table.out.find(id), std::string::npos) << id;
  const Outcome j = run("check-design " + quoted(study1) + " --studies 6 --participants 3 --bootstrap 50 --json");
  ASSERT_EQ(j.status, 0) << j.err;
  const auto report = nlohmann::json::parse(j.out);
  EXPECT_EQ(report["studies"], 6);
  EXPECT_TRUE(report["ok"]);
  ASSERT_EQ(report["conditions"].size(), 4u);
  for (const auto& c : report["conditions"]) {
    for (const char* key : {"bias", "sd", "coverage", "mean_trials"}) ASSERT_TRUE(c[key].is_number()) << c["id"] << " " << key;
    EXPECT_EQ(c["fitted"], 6);
    // The planted threshold is Table 2's; the group estimate lands near it, the spread is real.
    EXPECT_LT(std::abs(c["bias"].get<double>()), 0.1) << c;
    EXPECT_GT(c["sd"].get<double>(), 0.0);
    EXPECT_NEAR(c["mean_trials"].get<double>(), 200.0, 1e-9);  // each staircase's 200 trials
    EXPECT_NEAR(std::abs(c["mean"].get<double>() - c["bias"].get<double>() - c["truth"].get<double>()), 0.0, 1e-12);
  }
  const fs::path dir = scratch("check-design");
  fs::create_directories(dir);
  const fs::path strict = dir / "strict.toml";
  std::ofstream(strict) << read_file(kConfigs / "good.toml") << "\n[check]\nmax_sd = 0.000001\n";
  const Outcome bad = run("check-design " + quoted(strict) + " --studies 3 --participants 2 --bootstrap 20");
  EXPECT_EQ(bad.status, 1);
  EXPECT_NE(bad.err.find("H_accel: sd "), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("exceeds max_sd"), std::string::npos) << bad.err;
  EXPECT_EQ(std::count(bad.err.begin(), bad.err.end(), '\n'), 1) << bad.err;
  EXPECT_NE(bad.out.find("FAILS"), std::string::npos) << bad.out;
}

// What the report says it wrote, it wrote, and report.md shows no picture it did not draw: a
// fixed-level study has no staircases (and its one level no fit), a staircase study has both.
TEST(Study, TheReportNamesAndLinksOnlyTheFilesItWrote) {
  const fs::path dir = scratch("files");
  for (const char* config : {"human.toml", "composite.toml"}) {
    const fs::path logs = dir / config / "logs", out = dir / config / "report";
    ASSERT_EQ(run("simulate " + quoted(kConfigs / config) + " --participants 2 --out " + quoted(logs)).status, 0);
    const Outcome r = run("report " + quoted(logs) + " --out " + quoted(out) + " --bootstrap 20");
    ASSERT_EQ(r.status, 0) << r.err;
    const std::size_t open = r.out.rfind('('), close = r.out.rfind(')');
    ASSERT_TRUE(open != std::string::npos && close > open) << r.out;
    std::set<std::string> named;
    std::stringstream list(r.out.substr(open + 1, close - open - 1));
    for (std::string name; std::getline(list >> std::ws, name, ',');) named.insert(name);
    std::set<std::string> written;
    for (const auto& e : fs::directory_iterator(out)) written.insert(e.path().filename().string());
    EXPECT_EQ(named, written) << config;
    const std::string md = read_file(out / "report.md");
    for (std::size_t at = md.find("]("); at != std::string::npos; at = md.find("](", at + 2)) {
      const std::string target = md.substr(at + 2, md.find(')', at) - at - 2);
      EXPECT_TRUE(written.count(target)) << config << " links " << target;
    }
    EXPECT_EQ(written.count("staircases.png"), std::string(config) == "composite.toml" ? 1u : 0u) << config;
  }
}

// report uses complete sessions only: an aborted (or crashed, still running) one is left out and
// listed, unless --include-incomplete; a folder of unfinished sessions alone is refused.
TEST(Study, ReportLeavesOutUnfinishedSessionsAndSaysSo) {
  const fs::path dir = scratch("incomplete");
  ASSERT_EQ(run("simulate " + quoted(kConfigs / "good.toml") + " --participants 2 --out " + quoted(dir / "logs")).status, 0);
  const fs::path manifest = dir / "logs" / "tiny" / "sim-002" / "session-001" / "manifest.json";
  std::string text = read_file(manifest);
  const std::size_t at = text.find("\"state\": \"complete\"");
  ASSERT_NE(at, std::string::npos) << text;
  text.replace(at, 19, "\"state\": \"aborted\" ");
  std::ofstream(manifest, std::ios::trunc) << text;
  const Outcome r = run("report " + quoted(dir / "logs") + " --out " + quoted(dir / "report") + " --bootstrap 20");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("sim-002"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("aborted, not complete"), std::string::npos) << r.err;
  auto j = nlohmann::json::parse(read_file(dir / "report" / "report.json"));
  ASSERT_EQ(j["left_out"].size(), 1u);
  EXPECT_EQ(j["participants"], 1);
  EXPECT_EQ(j["conditions"][0]["n_trials"], 60);
  EXPECT_NE(read_file(dir / "report" / "report.md").find("## Left out"), std::string::npos);
  const Outcome all = run("report " + quoted(dir / "logs") + " --out " + quoted(dir / "report-all") + " --bootstrap 20 --include-incomplete");
  ASSERT_EQ(all.status, 0) << all.err;
  j = nlohmann::json::parse(read_file(dir / "report-all" / "report.json"));
  EXPECT_EQ(j["left_out"].size(), 0u);
  EXPECT_EQ(j["conditions"][0]["n_trials"], 120);
  fs::remove_all(dir / "logs" / "tiny" / "sim-001");
  const Outcome none = run("report " + quoted(dir / "logs") + " --out " + quoted(dir / "report-none"));
  EXPECT_EQ(none.status, 1);
  EXPECT_NE(none.err.find("no complete sessions"), std::string::npos) << none.err;
}

// Issue 12, item 4: a composite condition's own parts reach the stimuli, the log and the report,
// which gives eq. 8 for the threshold's two parts.
TEST(Study, CompositeConditionsTakeTheirPartsAsWeightsOfTheLevel) {
  const fs::path dir = scratch("composite");
  ASSERT_EQ(run("simulate " + quoted(kConfigs / "composite.toml") + " --participants 2 --out " + quoted(dir / "logs")).status, 0);
  int tests = 0;
  for (const char* who : {"sim-001", "sim-002"}) {
    std::ifstream log(session_log(dir / "logs", "composite", who));
    for (std::string line; std::getline(log, line);) {
      const auto t = nlohmann::json::parse(line);
      if (t["kind"] != "test") continue;
      ++tests;
      EXPECT_NEAR(t["error_horizontal"].get<double>(), t["level"].get<double>(), 1e-12);
      EXPECT_NEAR(t["error_vertical"].get<double>(), 0.5 * t["level"].get<double>(), 1e-12);
    }
  }
  EXPECT_EQ(tests, 120);
  const Outcome r = run("report " + quoted(dir / "logs") + " --out " + quoted(dir / "report") + " --bootstrap 20");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto c = nlohmann::json::parse(read_file(dir / "report" / "report.json"))["conditions"][0];
  const double threshold = c["threshold"].get<double>();
  ASSERT_GT(threshold, 0.0);
  EXPECT_NEAR(c["composite"]["horizontal"].get<double>(), threshold, 1e-12);
  EXPECT_NEAR(c["composite"]["vertical"].get<double>(), 0.5 * threshold, 1e-12);
  // Eq. 8 with the paper's thresholds for an acceleration: 0.10 m/s along, 0.22 m/s up.
  const double h = threshold / 0.10, v = 0.5 * threshold / 0.22;
  EXPECT_NEAR(c["composite"]["eq8"].get<double>(), h * h + v * v, 1e-9);
  EXPECT_NE(read_file(dir / "report" / "report.md").find("eq. 8"), std::string::npos);
}

// A lateral condition end to end: its levels reach the log as velocities across the jump (to
// the right: negative), and the report fits it, naming its error and direction, with no
// Table 2 value of its own.
TEST(Study, LateralConditionsRunAndReport) {
  const fs::path dir = scratch("lateral");
  ASSERT_EQ(run("simulate " + quoted(kConfigs / "lateral.toml") + " --participants 2 --out " + quoted(dir / "logs")).status, 0);
  int tests = 0;
  std::ifstream log(session_log(dir / "logs", "lateral", "sim-001"));
  for (std::string line; std::getline(log, line);) {
    const auto t = nlohmann::json::parse(line);
    if (t["kind"] != "test") continue;
    ++tests;
    EXPECT_EQ(t["error"], t["level"].get<double>() > 0 ? "lateral" : "none");
    EXPECT_NEAR(t["error_horizontal"].get<double>(), -t["level"].get<double>(), 1e-12);
    EXPECT_EQ(t["error_vertical"].get<double>(), 0.0);
    EXPECT_EQ(t["level_unit"], "m/s");
  }
  EXPECT_EQ(tests, 80);
  const Outcome r = run("report " + quoted(dir / "logs") + " --out " + quoted(dir / "report") + " --bootstrap 20");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto c = nlohmann::json::parse(read_file(dir / "report" / "report.json"))["conditions"][0];
  EXPECT_EQ(c["error"], "lateral");
  EXPECT_EQ(c["direction"], "right");
  EXPECT_TRUE(c["paper"].is_null());
  EXPECT_LT(c["threshold"].get<double>(), 0.0);  // to the right
}

// The report reads its thresholds at the study config's [analysis] target_dprime unless
// --target-dprime says otherwise: d' rises with the error, so the threshold at d' = 1 lies
// above the one at the paper's 0.25.
TEST(Study, TheReportReadsThresholdsAtTheConfigsTargetUnlessTold) {
  const fs::path dir = scratch("target");
  fs::create_directories(dir);
  {
    std::ofstream config(dir / "study.toml");
    config << read_file(kConfigs / "composite.toml") << "\n[analysis]\ntarget_dprime = 1.0\n";
  }
  ASSERT_EQ(run("simulate " + quoted(dir / "study.toml") + " --participants 2 --out " + quoted(dir / "logs")).status, 0);
  const auto report = [&](const std::string& flags, const std::string& name) {
    const Outcome r = run("report " + quoted(dir / "logs") + " --out " + quoted(dir / name) + " --bootstrap 20" + flags);
    EXPECT_EQ(r.status, 0) << r.err;
    return nlohmann::json::parse(read_file(dir / name / "report.json"));
  };
  const auto configured = report("", "configured"), told = report(" --target-dprime 0.25", "told");
  EXPECT_EQ(configured["target_dprime"].get<double>(), 1.0);
  EXPECT_EQ(told["target_dprime"].get<double>(), 0.25);
  EXPECT_GT(configured["conditions"][0]["threshold"].get<double>(), told["conditions"][0]["threshold"].get<double>());
  EXPECT_NE(read_file(dir / "configured" / "report.md").find("thresholds at d' = 1\n"), std::string::npos);
}

// Issue 11, Done 5: a yes/no study with a sphere condition has sphere catch trials, answered by
// an observer of that render mode, and the report gives each mode's false-alarm rate.
TEST(Study, EachRenderModeHasItsOwnCatchTrialsAndFalseAlarmRate) {
  const fs::path dir = scratch("sphereyn");
  ASSERT_EQ(run("simulate " + quoted(kConfigs / "sphere_yesno.toml") + " --participants 3 --out " + quoted(dir / "logs")).status, 0);
  std::map<std::string, std::pair<int, int>> catches;  // render -> (trials, "error" answers)
  for (const char* who : {"sim-001", "sim-002", "sim-003"}) {
    std::ifstream log(session_log(dir / "logs", "sphereyn", who));
    for (std::string line; std::getline(log, line);) {
      const auto t = nlohmann::json::parse(line);
      ASSERT_TRUE(t.contains("render")) << line;
      if (t["kind"] == "test") {
        EXPECT_EQ(t["render"], t["condition"] == "H_sphere" ? "sphere" : "human");
      }
      if (t["kind"] != "catch" || t["put_back"].get<bool>()) continue;
      auto& [n, yes] = catches[t["render"].get<std::string>()];
      ++n;
      yes += t["positive"].get<bool>();
    }
  }
  ASSERT_EQ(catches.size(), 2u);  // both modes have noise trials
  for (const auto& [render, counts] : catches) EXPECT_GT(counts.first, 30) << render;
  const Outcome r = run("report " + quoted(dir / "logs") + " --out " + quoted(dir / "report") + " --bootstrap 20");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(read_file(dir / "report" / "report.json"));
  for (const auto& c : j["conditions"]) {
    const std::string render = c["render"];
    const auto [n, yes] = catches[render];
    EXPECT_EQ(c["catch_trials"], n) << render;
    EXPECT_NEAR(c["false_alarm_rate"].get<double>(), static_cast<double>(yes) / n, 1e-12) << render;
    // The observers' own rates, 1 - Phi(c): 0.309 (c = 0.5) and 0.115 (c = 1.2), within 3.5 SE.
    const double p = render == "sphere" ? 0.1151 : 0.3085;
    EXPECT_NEAR(c["false_alarm_rate"].get<double>(), p, 3.5 * std::sqrt(p * (1 - p) / n)) << render;
  }
  EXPECT_NE(read_file(dir / "report" / "report.md").find("## False alarms (catch trials, by render mode)"), std::string::npos);
}

// Human vs sphere, simulated both ways from the yes/no example (6 participants; over 20 seeds
// of 12, scripts/compare-power.sh): with the sphere's thresholds planted 1.5 times the human's,
// the report's comparison finds the difference (likelihood-ratio p < 0.05, a ratio interval
// that holds 1.5); with none planted, it finds none. Each condition's planted
// threshold in the report follows the scale.
TEST(Study, TheReportComparesHumanAndSphereConditions) {
  BALLISTIC_HEAVY_TEST();
  const std::string example = read_file(fs::path(BALLISTIC_SOURCE_DIR) / "examples" / "human-vs-sphere-yesno.toml");
  ASSERT_NE(example.find("sphere_threshold_scale = 1.5"), std::string::npos);
  const auto compare = [&](const std::string& name, double scale) {
    const fs::path dir = scratch(name);
    const fs::path cfg = dir / "study.toml";
    std::string text = example;
    text.replace(text.find("sphere_threshold_scale = 1.5"), 28, "sphere_threshold_scale = " + std::to_string(scale));
    std::ofstream(cfg) << text;
    EXPECT_EQ(run("simulate " + quoted(cfg) + " --participants 6 --out " + quoted(dir / "logs")).status, 0);
    const Outcome r = run("report " + quoted(dir / "logs") + " --out " + quoted(dir / "report") + " --bootstrap 200");
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("H_accel_human vs H_accel_sphere: threshold ratio"), std::string::npos) << r.out;
    const auto j = nlohmann::json::parse(read_file(dir / "report" / "report.json"));
    EXPECT_NEAR(j["conditions"][1]["planted"].get<double>() / j["conditions"][0]["planted"].get<double>(), scale, 1e-9);
    EXPECT_TRUE(fs::exists(dir / "report" / "comparisons.png"));
    EXPECT_EQ(j["comparisons"].size(), 1u);
    return j["comparisons"][0];
  };
  const auto planted = compare("compare-planted", 1.5);
  EXPECT_EQ(planted["a"], "H_accel_human");
  EXPECT_EQ(planted["b"], "H_accel_sphere");
  EXPECT_LT(planted["p_lr"].get<double>(), 0.05) << planted;
  // The thresholds themselves, read at d' = 0.25 low on the functions, are far less certain
  // than the test on every trial: their ratio's interval holds the planted 1.5.
  EXPECT_LT(planted["ratio_ci"][0].get<double>(), 1.5) << planted;
  EXPECT_GT(planted["ratio_ci"][1].get<double>(), 1.5) << planted;
  EXPECT_GE(planted["participants"].get<int>(), 4) << planted;  // those whose own fits reach d' = 0.25 in both
  EXPECT_GE(planted["p_paired"].get<double>(), 2.0 / 64) << planted;  // 6 participants: at best 2 of 64 sign patterns
  EXPECT_LE(planted["p_paired"].get<double>(), 1.0) << planted;
  const auto none = compare("compare-none", 1.0);
  EXPECT_GT(none["p_lr"].get<double>(), 0.05) << none;
}

// With the paper's 0-9 ratings (the constant-stimuli example, 30 showings per level), the report
// gives each condition's binormal rating ROC by level band: d' rising with the level, near the
// planted observer's, which is Table 1's line (read from the reference TSV), within its
// standard error and the participants' spread; and the ROC plot.
TEST(Study, TheReportFitsRatingRocsByLevelBand) {
  BALLISTIC_HEAVY_TEST();
  std::map<std::string, std::pair<double, double>> table1;  // condition -> intercept, slope
  const fs::path reference = shared_dir() / "reference" / "table1_sensitivity.tsv";
  ASSERT_TRUE(fs::exists(reference)) << reference << " (../shared is needed)";
  for (const auto& row : read_tsv(reference)) table1[row.at("condition")] = {std::stod(row.at("intercept")), std::stod(row.at("slope"))};
  const fs::path dir = scratch("roc");
  std::string text = read_file(fs::path(BALLISTIC_SOURCE_DIR) / "examples" / "constant-stimuli.toml");
  for (std::size_t at; (at = text.find("repeats = 3\n")) != std::string::npos;) text.replace(at, 12, "repeats = 30\n");
  std::ofstream(dir / "study.toml") << text;
  ASSERT_EQ(run("simulate " + quoted(dir / "study.toml") + " --participants 8 --out " + quoted(dir / "logs")).status, 0);
  const Outcome r = run("report " + quoted(dir / "logs") + " --out " + quoted(dir / "report") + " --bootstrap 20");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(read_file(dir / "report" / "report.json"));
  for (const auto& c : j["conditions"]) {
    const auto& roc = c["roc"];
    ASSERT_EQ(roc.size(), 3u) << c["id"];
    const auto [intercept, slope] = table1.at(c["id"].get<std::string>());
    for (std::size_t b = 0; b < 3; ++b) {
      const double level = roc[b]["level"].get<double>(), d = roc[b]["dprime"].get<double>(), se = roc[b]["dprime_se"].get<double>();
      EXPECT_TRUE(roc[b]["from_ratings"].get<bool>()) << c["id"];
      EXPECT_GT(se, 0.0) << c["id"];
      EXPECT_LT(se, 0.3) << c["id"];
      EXPECT_NEAR(d, intercept + slope * level, 0.2 + 3 * se) << c["id"] << " band " << b;
      if (b > 0) {
        EXPECT_GT(level, roc[b - 1]["level"].get<double>()) << c["id"];
      }
    }
    EXPECT_GT(roc[2]["dprime"].get<double>(), roc[0]["dprime"].get<double>()) << c["id"];
  }
  EXPECT_TRUE(fs::exists(dir / "report" / "roc.png"));
  EXPECT_NE(read_file(dir / "report" / "report.md").find("## Rating ROC"), std::string::npos);
}
