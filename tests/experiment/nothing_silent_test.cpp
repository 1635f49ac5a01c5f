// Nothing accepted silently (issue 29): mixed studies, missing manifests, doubled sessions,
// cut sessions and the small refusals, each through the ballistic program.
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <regex>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_support.h"

using namespace ballistic::testing;

namespace {

const fs::path kConfigs = test_data_dir() / "configs";
// Above the trials.csv of one participant of good.toml (29 KB), below its fits.png (37 KB).
constexpr rlim_t kReportFileLimit = 33000;

using ballistic::testing::read_file;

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
  for (const std::string& field : std::vector<std::string>{"participant", "study", "session"}) {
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
// that reaches it anyway (a staircase ending by reversals) is saved as aborted, never complete,
// and the command fails saying so.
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
  EXPECT_EQ(cut.status, 1) << cut.err;
  EXPECT_NE(cut.err.find("stopped at [study] max_trials = 30 before its schedule was done (saved as aborted"), std::string::npos) << cut.err;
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

namespace {

// The program run with `args` (no shell) under a 60 s bound, with its peak memory. With
// `file_limit`, no file it writes may grow past that many bytes (RLIMIT_FSIZE, its signal
// ignored): a write past it fails as on a full disk.
struct Measured {
  int status = -1;  // exit status; -1: killed at the bound or by a signal
  long peak_kib = 0;
  std::string err;
};

Measured run_measured(const std::vector<std::string>& args, rlim_t file_limit = 0) {
  const fs::path err_file = fs::temp_directory_path() / ("ballistic-measured-" + std::to_string(::getpid()) + ".err");
  const pid_t pid = fork();
  if (pid == 0) {
    std::vector<std::string> copy = args;
    std::string exe = BALLISTIC_EXE;
    std::vector<char*> argv{exe.data()};
    for (auto& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    const int null = ::open("/dev/null", O_WRONLY);
    const int err = ::open(err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(null, 1);
    dup2(err, 2);
    ::alarm(60);  // a read that never ends is a failure, not a hang
    if (file_limit > 0) {
      ::signal(SIGXFSZ, SIG_IGN);
      const struct rlimit limit{file_limit, file_limit};
      ::setrlimit(RLIMIT_FSIZE, &limit);
    }
    execv(exe.c_str(), argv.data());
    _exit(127);
  }
  Measured m;
  int st = 0;
  struct rusage use {};
  wait4(pid, &st, 0, &use);
  m.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  m.peak_kib = use.ru_maxrss;
  m.err = read_file(err_file);
  fs::remove(err_file);
  return m;
}

// good.toml reading its jumps from `source`.
fs::path config_with_source(const fs::path& dir, const std::string& name, const fs::path& source) {
  std::string text = read_file(kConfigs / "good.toml");
  text.replace(text.find("builtin = [1, 2]"), 16, "files = [\"" + source.string() + "\"]");
  const fs::path p = dir / (name + ".toml");
  write_file(p, text);
  return p;
}

}  // namespace

// A source that is a device, a FIFO or a 1 GB (sparse) file is refused by name before any of it
// is read: one line, exit 1, under 50 MiB of memory, and no session folder.
TEST(NothingSilent, SourcesAreReadWithLimits) {
  const fs::path dir = scratch("read-limits");
  ASSERT_EQ(::mkfifo((dir / "fifo.bvh").c_str(), 0644), 0);
  {
    std::ofstream big(dir / "big.bvh");
    big << "HIERARCHY\n";
  }
  fs::resize_file(dir / "big.bvh", std::uintmax_t{1} << 30);  // sparse: no disk used
  const std::vector<std::pair<fs::path, std::string>> cases = {
      {"/dev/zero", "/dev/zero: is a device, not a regular file"},
      {dir / "fifo.bvh", "fifo.bvh: is a FIFO, not a regular file"},
      {dir / "big.bvh", "big.bvh: 1073741824 bytes, more than the 64 MiB a BVH file may hold"},
  };
  // 50 MiB at most; under the sanitizers, 50 MiB above what the program takes to print its
  // version (their shadow memory alone is more).
#ifdef BALLISTIC_SANITIZED
  const long limit_kib = run_measured({"--version"}).peak_kib + 50 * 1024;
#else
  const long limit_kib = 50 * 1024;
#endif
  int i = 0;
  for (const auto& [source, fragment] : cases) {
    const fs::path cfg = config_with_source(dir, "source" + std::to_string(i++), source);
    for (const std::vector<std::string>& args :
         {std::vector<std::string>{"simulate", cfg.string(), "--participants", "1", "--out", (dir / "logs").string()},
          std::vector<std::string>{"inspect", source.string()}}) {
      const Measured m = run_measured(args);
      EXPECT_EQ(m.status, 1) << args[0] << " " << source << ": " << m.err;
      EXPECT_NE(m.err.find(fragment), std::string::npos) << m.err;
      EXPECT_EQ(std::count(m.err.begin(), m.err.end(), '\n'), 1) << m.err;
      EXPECT_LT(m.peak_kib, limit_kib) << args[0] << " " << source;
    }
  }
  EXPECT_FALSE(fs::exists(dir / "logs"));
  // A config, a log and a manifest that are FIFOs are refused the same way, never waited on.
  ASSERT_EQ(::mkfifo((dir / "config.toml").c_str(), 0644), 0);
  const Measured config = run_measured({"simulate", (dir / "config.toml").string(), "--participants", "1", "--out", (dir / "c").string()});
  EXPECT_EQ(config.status, 1);
  EXPECT_NE(config.err.find("config.toml: is a FIFO"), std::string::npos) << config.err;
  ASSERT_EQ(run(simulate(kConfigs / "good.toml", dir / "logs")).status, 0);
  const fs::path session = dir / "logs" / "tiny" / "sim-001" / "session-001";
  fs::remove(session / "trials.jsonl");
  ASSERT_EQ(::mkfifo((session / "trials.jsonl").c_str(), 0644), 0);
  const Measured verify = run_measured({"verify", (dir / "logs").string()});
  EXPECT_EQ(verify.status, 1);
  const Outcome listed = run("verify " + quoted(dir / "logs"));
  EXPECT_NE(listed.out.find("trials.jsonl: is a FIFO, not a regular file"), std::string::npos) << listed.out;
  // A Frame Time no capture has is refused at read, naming the line.
  write_file(dir / "slow.bvh", "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0 0\n\tCHANNELS 3 Xposition Yposition Zposition\n\tEnd Site\n\t{\n\t\tOFFSET 0 1 0\n\t}\n}\n"
                               "MOTION\nFrames: 2\nFrame Time: 1000\n0 0 0\n0 0 0\n");
  const Outcome slow = run("inspect " + quoted(dir / "slow.bvh"));
  EXPECT_EQ(slow.status, 1);
  EXPECT_NE(slow.err.find("slow.bvh:13: Frame Time 1000.000000 s: at most 1 s per frame"), std::string::npos) << slow.err;
}

// Symbolic links inside a session folder are never followed: a `lock` or a `trials.jsonl` that
// is one is refused, naming it, and the file it points to is untouched.
TEST(NothingSilent, NoLinkInASessionFolderIsFollowed) {
  const fs::path dir = scratch("links");
  ASSERT_EQ(run(simulate(kConfigs / "good.toml", dir / "logs")).status, 0);
  const fs::path session = dir / "logs" / "tiny" / "sim-001" / "session-001";
  auto manifest = nlohmann::json::parse(read_file(session / "manifest.json"));
  manifest["state"] = "running";
  write_file(session / "manifest.json", manifest.dump(2));
  const std::string precious = "a file of the user's\n";
  write_file(dir / "precious.txt", precious);

  fs::remove(session / "lock");
  fs::create_symlink(dir / "precious.txt", session / "lock");
  const Outcome lock = run(simulate(kConfigs / "good.toml", dir / "logs", "--resume"));
  EXPECT_EQ(lock.status, 1);
  EXPECT_NE(lock.err.find((session / "lock").string() + ": is a symbolic link"), std::string::npos) << lock.err;
  EXPECT_EQ(read_file(dir / "precious.txt"), precious);
  fs::remove(session / "lock");

  const std::string log = read_file(session / "trials.jsonl");
  fs::rename(session / "trials.jsonl", dir / "elsewhere.jsonl");
  fs::create_symlink(dir / "elsewhere.jsonl", session / "trials.jsonl");
  for (const std::string extra : {"--resume", "--resume --force"}) {
    const Outcome linked = run(simulate(kConfigs / "good.toml", dir / "logs", extra));
    EXPECT_EQ(linked.status, 1) << extra;
    EXPECT_NE(linked.err.find((session / "trials.jsonl").string() + ": is a symbolic link"), std::string::npos) << linked.err;
    EXPECT_EQ(read_file(dir / "elsewhere.jsonl"), log) << extra;
  }
  const Outcome verify = run("verify " + quoted(dir / "logs"));
  EXPECT_EQ(verify.status, 1);
  EXPECT_NE(verify.out.find("trials.jsonl: is a symbolic link"), std::string::npos) << verify.out;
}

// The manifest pins each source motion by its hash: a source replaced between a kill and its
// resume is refused, naming it; --force resumes and says what changed, on stderr and in the
// manifest's repairs.
TEST(NothingSilent, AResumeRefusesAChangedSource) {
  const fs::path dir = scratch("pinned");
  ASSERT_EQ(run("synth --out " + quoted(dir)).status, 0);
  const fs::path cfg = config_with_source(dir, "files", dir / "jump01.bvh");
  ASSERT_EQ(run(simulate(cfg, dir / "logs")).status, 0);
  const fs::path session = dir / "logs" / "tiny" / "sim-001" / "session-001";
  auto manifest = nlohmann::json::parse(read_file(session / "manifest.json"));
  ASSERT_TRUE(manifest.contains("source_hashes")) << manifest.dump();
  const std::string hash = manifest["source_hashes"]["jump01.bvh"];
  EXPECT_EQ(hash.size(), 16u);
  manifest["state"] = "running";  // as if killed
  write_file(session / "manifest.json", manifest.dump(2));
  const std::string log = read_file(session / "trials.jsonl");
  fs::copy_file(dir / "jump02.bvh", dir / "jump01.bvh", fs::copy_options::overwrite_existing);
  const Outcome refused = run(simulate(cfg, dir / "logs", "--resume"));
  EXPECT_EQ(refused.status, 1);
  EXPECT_NE(refused.err.find("the source motions changed since the session began: jump01.bvh changed (hash " + hash + ", now "),
            std::string::npos) << refused.err;
  EXPECT_EQ(read_file(session / "trials.jsonl"), log);
  const Outcome forced = run(simulate(cfg, dir / "logs", "--resume --force"));
  ASSERT_EQ(forced.status, 0) << forced.err;
  EXPECT_NE(forced.err.find("warning: the source motions changed since the session began: jump01.bvh changed"), std::string::npos)
      << forced.err;
  const auto after = nlohmann::json::parse(read_file(session / "manifest.json"));
  ASSERT_EQ(after["repairs"].size(), 1u) << after.dump();
  EXPECT_NE(after["repairs"][0].get<std::string>().find("resumed (forced) with changed source motions: jump01.bvh changed"), std::string::npos);
  EXPECT_NE(after["source_hashes"]["jump01.bvh"], hash);  // what the rest of the session showed
}

// A PNG that cannot be written whole (a full disk; here a file size limit) is an error that
// names it and leaves nothing behind; a report that fails half-way leaves none of its files.
TEST(NothingSilent, WritesThatFailAreErrorsAndLeaveNothing) {
  const fs::path dir = scratch("full");
  write_file(dir / "data.tsv", "level k n\n0.1 12 20\n0.2 15 20\n0.4 19 20\n");
  const Measured png = run_measured({"fit", (dir / "data.tsv").string(), "--task", "2afc", "--bootstrap", "20", "--plot",
                                     (dir / "fit.png").string()}, 4096);
  EXPECT_EQ(png.status, 1) << png.err;
  EXPECT_NE(png.err.find((dir / "fit.png").string() + ": cannot be written"), std::string::npos) << png.err;
  EXPECT_FALSE(fs::exists(dir / "fit.png"));
  for (const auto& e : fs::directory_iterator(dir)) EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos) << e.path();

  ASSERT_EQ(run("simulate " + quoted(kConfigs / "good.toml") + " --participants 1 --out " + quoted(dir / "logs")).status, 0);
  // trials.csv fits under the limit, fits.png does not.
  const Measured report = run_measured({"report", (dir / "logs").string(), "--out", (dir / "report").string(), "--bootstrap", "20"},
                                       kReportFileLimit);
  EXPECT_EQ(report.status, 1) << report.err;
  EXPECT_NE(report.err.find("cannot be written"), std::string::npos) << report.err;
  EXPECT_FALSE(fs::exists(dir / "report")) << "a failed report left its folder";
}

// Issue 28, item 4: every level a condition can reach is made on every source at load. A 2AFC
// vertical human-vs-sphere study whose staircases reach 1.5 m/s is refused before anything is
// written, naming the condition, the level and the source; with its largest level lowered it
// runs to the end.
TEST(NothingSilent, ALevelThatCannotBeShownIsRefusedBeforeTheFirstTrial) {
  const fs::path dir = scratch("unshowable");
  const fs::path cfg = kConfigs / "vertical_too_far.toml";
  const Outcome refused = run("simulate " + quoted(cfg) + " --participants 2 --out " + quoted(dir / "logs"));
  EXPECT_EQ(refused.status, 1);
  EXPECT_NE(refused.err.find("condition V_down_human: level "), std::string::npos) << refused.err;
  EXPECT_NE(refused.err.find(" m/s on builtin:jump0"), std::string::npos) << refused.err;
  EXPECT_NE(refused.err.find("cannot be shown"), std::string::npos) << refused.err;
  EXPECT_EQ(std::count(refused.err.begin(), refused.err.end(), '\n'), 1) << refused.err;
  EXPECT_FALSE(fs::exists(dir / "logs"));
  const Outcome design = run("check-design " + quoted(cfg) + " --studies 2 --participants 1");
  EXPECT_EQ(design.status, 1);
  EXPECT_NE(design.err.find("cannot be shown"), std::string::npos) << design.err;

  std::string text = read_file(cfg);
  for (std::size_t at; (at = text.find("max = 1.5")) != std::string::npos;) text.replace(at, 9, "max = 0.6");
  write_file(dir / "within.toml", text);
  const Outcome ran = run("simulate " + quoted(dir / "within.toml") + " --participants 2 --out " + quoted(dir / "logs"));
  ASSERT_EQ(ran.status, 0) << ran.err;
  EXPECT_EQ(run("verify " + quoted(dir / "logs")).status, 0);
}

// A study or participant may be called session-5, and a session verified from inside itself
// ("session-001/."): neither is mistaken for a damaged session.
TEST(NothingSilent, FoldersThatLookLikeSessionsAreNotMistakenForThem) {
  const fs::path dir = scratch("session-names");
  ASSERT_EQ(run(simulate(renamed_config(dir, "session-5"), dir / "logs")).status, 0);
  const Outcome all = run("verify " + quoted(dir / "logs"));
  EXPECT_EQ(all.status, 0) << all.out;
  EXPECT_NE(all.out.find("2 sessions: 2 verify"), std::string::npos) << all.out;
  const Outcome inside = run("verify " + quoted(dir / "logs" / "session-5" / "sim-001" / "session-001" / "."));
  EXPECT_EQ(inside.status, 0) << inside.out;
  EXPECT_NE(inside.out.find("1 sessions: 1 verify"), std::string::npos) << inside.out;
}
