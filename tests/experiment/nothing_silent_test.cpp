// Nothing accepted silently (issue 29): mixed studies, missing manifests, doubled sessions,
// cut sessions and the small refusals, each through the ballistic program.
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <regex>
#include <string>
#include <vector>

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

void write_file(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary | std::ios::trunc) << text; }

// good.toml under another study name.
fs::path renamed_config(const fs::path& dir, const std::string& name) {
  std::string text = read_file(kConfigs / "good.toml");
  text.replace(text.find("name = \"tiny\""), 13, "name = \"" + name + "\"");
  const fs::path p = dir / (name + ".toml");
  write_file(p, text);
  return p;
}

std::string simulate(const fs::path& config, const fs::path& out, const std::string& extra = "") {
  return "simulate " + quoted(config) + " --participants 2 --out " + quoted(out) + " " + extra;
}

}  // namespace

// Two studies in one folder: the report names both and refuses; --study picks one, and its
// trials are that study's alone.
TEST(NothingSilent, AReportIsOfOneStudy) {
  const fs::path dir = scratch("two-studies");
  ASSERT_EQ(run(simulate(kConfigs / "good.toml", dir / "logs")).status, 0);
  ASSERT_EQ(run(simulate(renamed_config(dir, "other"), dir / "logs")).status, 0);
  const Outcome mixed = run("report " + quoted(dir / "logs") + " --out " + quoted(dir / "report") + " --bootstrap 20");
  EXPECT_EQ(mixed.status, 1);
  EXPECT_NE(mixed.err.find("holds sessions of 2 studies (other, tiny); a report is of one: --study NAME picks it"), std::string::npos)
      << mixed.err;
  EXPECT_FALSE(fs::exists(dir / "report"));

  const Outcome one = run("report " + quoted(dir / "logs") + " --out " + quoted(dir / "report") + " --bootstrap 20 --study tiny");
  ASSERT_EQ(one.status, 0) << one.err;
  const auto j = nlohmann::json::parse(read_file(dir / "report" / "report.json"));
  EXPECT_EQ(j["participants"], 2);
  EXPECT_EQ(j["by_session"].size(), 2u);
  const std::string csv = read_file(dir / "report" / "trials.csv");
  EXPECT_EQ(csv.find("\nother,"), std::string::npos);
  EXPECT_NE(csv.find("\ntiny,"), std::string::npos);

  const Outcome missing = run("report " + quoted(dir / "logs") + " --out " + quoted(dir / "report-x") + " --study nosuch");
  EXPECT_EQ(missing.status, 1);
  EXPECT_NE(missing.err.find("no sessions of study 'nosuch' (it holds other, tiny)"), std::string::npos) << missing.err;

  // An existing report is not replaced unless asked.
  const std::string before = read_file(dir / "report" / "report.md");
  const Outcome again = run("report " + quoted(dir / "logs") + " --out " + quoted(dir / "report") + " --bootstrap 20 --study tiny");
  EXPECT_EQ(again.status, 1);
  EXPECT_NE(again.err.find("report.md: a report is there already; --overwrite replaces it"), std::string::npos) << again.err;
  EXPECT_EQ(read_file(dir / "report" / "report.md"), before);
  EXPECT_EQ(run("report " + quoted(dir / "logs") + " --out " + quoted(dir / "report") + " --bootstrap 20 --study tiny --overwrite").status, 0);
}

// A manifest's study, participant or session that disagrees with its folder fails verify and
// stops the report, naming the field.
TEST(NothingSilent, AManifestMustMatchItsFolder) {
  const fs::path dir = scratch("moved-manifest");
  ASSERT_EQ(run(simulate(kConfigs / "good.toml", dir / "logs")).status, 0);
  for (const std::string field : std::vector<std::string>{"participant", "study", "session"}) {
    const fs::path manifest = dir / "logs" / "tiny" / "sim-002" / "session-001" / "manifest.json";
    const std::string original = read_file(manifest);
    auto m = nlohmann::json::parse(original);
    m[field] = "edited";
    write_file(manifest, m.dump(2) + "\n");
    const Outcome v = run("verify " + quoted(dir / "logs"));
    EXPECT_EQ(v.status, 1) << field;
    EXPECT_NE(v.out.find("field '" + field + "' is 'edited', but the manifest sits in the folder"), std::string::npos) << v.out;
    EXPECT_NE(v.out.find("ok       " + (dir / "logs" / "tiny" / "sim-001" / "session-001").string()), std::string::npos) << v.out;
    const Outcome r = run("report " + quoted(dir / "logs") + " --out " + quoted(dir / ("report-" + field)) + " --bootstrap 20");
    EXPECT_EQ(r.status, 1) << field;
    write_file(manifest, original);
  }
  EXPECT_EQ(run("verify " + quoted(dir / "logs")).status, 0);
}

// A deleted manifest: verify lists the session (exit 1), the report stops on it, and --resume
// refuses to append a second run to its log. A garbage manifest does not stop verify from
// checking the other sessions.
TEST(NothingSilent, ASessionWithoutItsManifestIsReportedAndNeverAppendedTo) {
  const fs::path dir = scratch("no-manifest");
  ASSERT_EQ(run(simulate(kConfigs / "good.toml", dir / "logs")).status, 0);
  const fs::path session = dir / "logs" / "tiny" / "sim-001" / "session-001";
  const std::string log = read_file(session / "trials.jsonl");
  fs::remove(session / "manifest.json");
  const Outcome v = run("verify " + quoted(dir / "logs"));
  EXPECT_EQ(v.status, 1);
  EXPECT_NE(v.out.find("DAMAGED  " + session.string() + ": " + (session / "manifest.json").string() + ": no manifest (the log holds"),
            std::string::npos) << v.out;
  EXPECT_NE(v.out.find("2 sessions: 1 verify"), std::string::npos) << v.out;
  const Outcome r = run("report " + quoted(dir / "logs") + " --out " + quoted(dir / "report") + " --bootstrap 20");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("no manifest"), std::string::npos) << r.err;

  const Outcome resumed = run(simulate(kConfigs / "good.toml", dir / "logs", "--resume"));
  EXPECT_EQ(resumed.status, 1);
  EXPECT_NE(resumed.err.find("manifest.json: missing, but"), std::string::npos) << resumed.err;
  EXPECT_NE(resumed.err.find("nothing was changed"), std::string::npos) << resumed.err;
  EXPECT_EQ(read_file(session / "trials.jsonl"), log);  // not one line appended

  write_file(session / "manifest.json", "{ not json");
  const Outcome garbage = run("verify " + quoted(dir / "logs"));
  EXPECT_EQ(garbage.status, 1);
  EXPECT_NE(garbage.out.find("not a session manifest"), std::string::npos) << garbage.out;
  EXPECT_NE(garbage.out.find("ok       " + (dir / "logs" / "tiny" / "sim-002" / "session-001").string()), std::string::npos)
      << garbage.out;
}

// Two plain starts of one participant at once, 100 times: never two sessions; one start runs and
// the other is refused (or, started after the first made its folder, told it has a session).
TEST(NothingSilent, TwoStartsAtOnceGiveOneSession) {
  const fs::path dir = scratch("double-start");
  int refused = 0;
  for (int i = 0; i < 100; ++i) {
    const fs::path out = dir / std::to_string(i);
    std::vector<pid_t> pids;
    for (int k = 0; k < 2; ++k) {
      const pid_t pid = fork();
      if (pid == 0) {
        const std::string exe = BALLISTIC_EXE, cfg = (kConfigs / "good.toml").string(), o = out.string();
        const int null = ::open("/dev/null", O_WRONLY);
        dup2(null, 1);
        dup2(null, 2);
        execl(exe.c_str(), exe.c_str(), "simulate", cfg.c_str(), "--participants", "1", "--out", o.c_str(), (char*)nullptr);
        _exit(127);
      }
      pids.push_back(pid);
    }
    int ok = 0;
    for (pid_t pid : pids) {
      int st = 0;
      waitpid(pid, &st, 0);
      ok += WIFEXITED(st) && WEXITSTATUS(st) == 0;
    }
    std::vector<std::string> sessions;
    for (const auto& e : fs::directory_iterator(out / "tiny" / "sim-001")) sessions.push_back(e.path().filename().string());
    EXPECT_EQ(sessions, std::vector<std::string>{"session-001"}) << "try " << i;
    EXPECT_EQ(ok, 1) << "try " << i;
    refused += ok == 1;
  }
  EXPECT_EQ(refused, 100);
}

// [study] max_trials: a schedule longer than it is refused at load naming the key; a session
// that reaches it anyway (a staircase ending by reversals) is aborted, never complete.
TEST(NothingSilent, MaxTrialsNeverCutsASessionSilently) {
  const fs::path dir = scratch("max-trials");
  std::string text = read_file(kConfigs / "good.toml");
  const std::string short_cap = std::regex_replace(text, std::regex("seed = 5"), "seed = 5\nmax_trials = 100");
  write_file(dir / "short.toml", short_cap);
  const Outcome refused = run(simulate(dir / "short.toml", dir / "logs"));
  EXPECT_EQ(refused.status, 1);
  EXPECT_NE(refused.err.find("short.toml:4: study.max_trials: the schedule takes at least 120 trials"), std::string::npos) << refused.err;
  EXPECT_FALSE(fs::exists(dir / "logs"));

  // Reversals: 8 of them take far more than 30 trials of a 1-up-3-down staircase.
  std::string by_reversals = std::regex_replace(short_cap, std::regex("max_trials = 100"), "max_trials = 30");
  by_reversals = std::regex_replace(by_reversals, std::regex("trials = 60, reversals = 0"), "trials = 0, reversals = 8");
  by_reversals = std::regex_replace(by_reversals, std::regex("1-up-1-down"), "1-up-3-down");
  by_reversals = std::regex_replace(by_reversals, std::regex("1-up-2-down"), "1-up-3-down");
  write_file(dir / "reversals.toml", by_reversals);
  const Outcome cut = run(simulate(dir / "reversals.toml", dir / "logs"));
  ASSERT_EQ(cut.status, 0) << cut.err;
  EXPECT_NE(cut.err.find("stopped at [study] max_trials = 30 before its schedule was done (marked aborted"), std::string::npos) << cut.err;
  const auto m = nlohmann::json::parse(read_file(dir / "logs" / "tiny" / "sim-001" / "session-001" / "manifest.json"));
  EXPECT_EQ(m["state"], "aborted");
  EXPECT_EQ(m["trials"], 30);
  const Outcome report = run("report " + quoted(dir / "logs") + " --out " + quoted(dir / "report") + " --bootstrap 20");
  EXPECT_EQ(report.status, 1);  // nothing complete to report
  EXPECT_NE(report.err.find("no complete sessions"), std::string::npos) << report.err;
}

// The small ones: a negative --seed, an empty --out, an option as a participant id.
TEST(NothingSilent, SmallValuesAreRefusedNamingThem) {
  const fs::path dir = scratch("small");
  const std::string cfg = quoted(kConfigs / "good.toml");
  const Outcome seed = run("simulate " + cfg + " --participants 1 --seed -5 --out " + quoted(dir / "a"));
  EXPECT_NE(seed.status, 0);
  EXPECT_NE(seed.err.find("--seed"), std::string::npos) << seed.err;
  const Outcome design = run("check-design " + cfg + " --studies 2 --seed -5");
  EXPECT_NE(design.status, 0);
  EXPECT_NE(design.err.find("--seed"), std::string::npos) << design.err;
  EXPECT_FALSE(fs::exists(dir / "a"));
  for (const std::string& cmd : std::vector<std::string>{"simulate " + cfg + " --participants 1 --out ''", "report " + quoted(dir) + " --out ''",
                                 "synth --out ''", "render x.bvh --out ''"}) {
    const Outcome r = run(cmd);
    EXPECT_NE(r.status, 0) << cmd;
    EXPECT_NE(r.err.find("--out"), std::string::npos) << cmd << ": " << r.err;
    EXPECT_NE(r.err.find("must not be empty"), std::string::npos) << cmd << ": " << r.err;
  }
  const Outcome help = run("simulate " + cfg + " --participants 1 --out " + quoted(dir / "b") + " --seed 1.5");
  EXPECT_NE(help.status, 0);
  EXPECT_FALSE(fs::exists(dir / "b"));
}
