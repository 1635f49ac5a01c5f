// simulate, run and report: whole studies, headless or with participants, and their report.
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <memory>
#include <mutex>
#include <thread>

#include "ballistic/experiment/commands.h"
#include "cli_checks.h"
#include "ballistic/experiment/config.h"
#include "ballistic/experiment/participant_texts.h"
#include "ballistic/experiment/report.h"
#include "ballistic/experiment/session.h"
#include "drawing.h"
#include "formatting.h"

namespace ballistic::experiment {
namespace {

StudyConfig load(const std::string& path) {
  try {
    return load_config(path);
  } catch (const ConfigError& e) {
    throw CommandError(e.what());
  }
}

struct SimulateArgs {
  std::string config, out;
  int participants = 12;
  long long seed = -1;
  bool resume = false, new_session = false, force = false;
  int threads = 2;
};

// Runs every simulated participant on a.threads threads, with a progress bar on a terminal;
// the first failure is rethrown once all threads are done. Returns the trials logged.
long simulate_participants(const SimulateArgs& a, const StudyConfig& c, const Sources& sources) {
  std::atomic<int> next{0}, done{0};
  std::atomic<long> trials{0};
  std::mutex error_mutex;
  std::string error;
  const bool tty = ::isatty(STDERR_FILENO);
  const auto progress = [&] {
    if (!tty) return;
    const int d = done.load();
    const int width = 30, filled = width * d / a.participants;
    std::fprintf(stderr, "\r[%.*s%*s] %d/%d participants, %ld trials", filled, "##############################", width - filled, "", d,
                 a.participants, trials.load());
  };
  const auto worker = [&] {
    for (int p; (p = next++) < a.participants;) {
      char id[32];
      std::snprintf(id, sizeof id, "sim-%03d", p + 1);
      try {
        auto responder = make_simulated_responder(c, p);
        SessionOptions o;
        o.out = a.out;
        o.participant = id;
        o.participant_index = p;
        o.resume = a.resume;
        o.new_session = a.new_session;
        o.force = a.force;
        o.on_trial = [&](int) { if (++trials % 200 == 0) progress(); };
        const auto r = run_session(c, sources, *responder, o);
        if (r.cut_short) throw std::runtime_error(r.warning);  // saved; the command fails with it
        if (!r.warning.empty()) std::fprintf(stderr, "\nwarning: %s\n", r.warning.c_str());
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (error.empty()) error = std::string(id) + ": " + e.what();
      }
      ++done;
      progress();
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < std::min(a.threads, a.participants); ++t) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  if (tty) std::fprintf(stderr, "\n");
  if (!error.empty()) throw CommandError(error);
  return trials.load();
}

void add_simulate_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("simulate", "Run a whole study headless with simulated participants");
  auto a = std::make_shared<SimulateArgs>();
  cmd->add_option("CONFIG", a->config, "Study config (TOML)")->required();
  cmd->add_option("--participants", a->participants, "Simulated participants")->capture_default_str()->check(CLI::Range(1, 10000));
  cmd->add_option("--out", a->out, "Output folder")->required()->check(non_empty());
  cmd->add_option("--seed", a->seed, "Replace the config's seed")->check(seed_range());
  auto* resume = cmd->add_flag("--resume", a->resume, "Continue each participant's latest session from its log");
  cmd->add_flag("--new-session", a->new_session, "Start a further session for participants who have one")->excludes(resume);
  cmd->add_flag("--force", a->force, "Resume even if the config changed");
  cmd->add_option("--threads", a->threads, "Worker threads")->capture_default_str()->check(CLI::Range(1, 64));
  cmd->callback([a] {
    StudyConfig c = load(a->config);
    if (a->seed >= 0) c.seed = static_cast<std::uint64_t>(a->seed);
    const long trials = simulate_participants(*a, c, load_sources(c));
    std::printf("simulated %d participants of %s into %s (%ld trials)\n", a->participants, c.name.c_str(), a->out.c_str(), trials);
  });
}

void add_run_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("run", "Run a study with a participant at the display");
  struct Args { std::string config, participant, out; bool resume = false, new_session = false, force = false; };
  auto a = std::make_shared<Args>();
  cmd->add_option("CONFIG", a->config, "Study config (TOML)")->required();
  cmd->add_option("--participant", a->participant, "Participant id: letters, digits, '-' and '_', the first a letter or digit")->required();
  cmd->add_option("--out", a->out, "Output folder")->required()->check(non_empty());
  auto* resume = cmd->add_flag("--resume", a->resume, "Continue the participant's latest session from its log");
  cmd->add_flag("--new-session", a->new_session, "Start a further session for a participant who has one")->excludes(resume);
  cmd->add_flag("--force", a->force, "Resume even if the config changed");
  cmd->callback([a] {
    const StudyConfig c = load(a->config);
    const Sources sources = load_sources(c);
    SessionOptions o;
    o.out = a->out;
    o.participant = a->participant;
    o.resume = a->resume;
    o.new_session = a->new_session;
    o.force = a->force;
    o.mode = "run";
    check_before_run(c, sources, o);  // what can be refused is, before the window opens
    auto responder = drawing().human_responder(c, participant_texts(c));
    const auto r = run_session(c, sources, *responder, o);
    if (r.cut_short) throw CommandError(r.dir.string() + ": " + r.warning);  // saved; not the participant's doing
    if (!r.warning.empty()) std::fprintf(stderr, "warning: %s\n", r.warning.c_str());
    std::printf("%s: %d trials (%d put back, %d counted although late, %d answered faster than %.2f s, %d with keys during the "
                "stimulus, %d shown again after a pause), %s\n",
                r.dir.string().c_str(), r.trials, r.put_backs, r.shown_late, r.fast, c.min_rt, r.anticipated, r.reshown,
                r.aborted ? "stopped by the participant (resume with --resume)" : "complete");
    if (r.aborted) throw SessionStopped();
  });
}

void add_report_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("report", "Thresholds, tables like the paper's and plots from a study's sessions");
  struct Args { std::string dir, out; ReportOptions options; };
  auto a = std::make_shared<Args>();
  cmd->add_option("DIR", a->dir, "Folder of session logs (simulate's or run's --out)")->required();
  cmd->add_option("--out", a->out, "Report folder")->required()->check(non_empty());
  auto* dprime = cmd->add_option("--target-dprime", a->options.target_dprime,
                                 "Thresholds at this d' (default: the study config's target; without one, where its design converges)")
                     ->check(CLI::Range(0.01, 5.0));
  cmd->add_option("--target-probability", a->options.target_probability, "2AFC: thresholds at this probability of a correct answer")
      ->check(CLI::Range(0.5, 1.0).description("in (0.5, 1)"))
      ->excludes(dprime);
  cmd->add_option("--bootstrap", a->options.bootstrap, "Bootstrap samples")->capture_default_str()->check(CLI::Range(20, 100000));
  cmd->add_flag("--force", a->options.force, "Use the records that verify of a damaged session (the report lists what it left out)");
  cmd->add_flag("--include-incomplete", a->options.include_incomplete, "Use running (crashed) and aborted sessions too");
  cmd->add_option("--study", a->options.study, "The study to report, when DIR holds sessions of several");
  cmd->add_flag("--overwrite", a->options.overwrite, "Replace a report already in --out");
  cmd->callback([a] {
    const Report report = write_report(a->dir, a->out, a->options);
    const auto& rows = report.conditions;
    // The group threshold (a shared fit, jackknife interval) first, then the pooled fit and the paper's Table 2.
    std::printf("%-14s %-7s %16s %22s %9s %16s %22s %-16s %7s %9s\n", "condition", "render", "group", "95% interval", "s.e.",
                "pooled", "95% interval", "model", "trials", "paper");
    for (const auto& c : rows) {
      char paper[32] = "-";
      if (c.has_paper) std::snprintf(paper, sizeof paper, "%.3f", c.paper);
      const std::string model = model_name(c.group_family) + "; " + model_name(c.family);
      std::printf("%-14s %-7s %9.3f %-6s [%9.3f, %9.3f] %9.3f %9.3f %-6s [%9.3f, %9.3f] %-16s %7d %9s\n", c.id.c_str(), c.render.c_str(),
                  c.group_threshold, c.unit.c_str(), c.group_threshold_ci[0], c.group_threshold_ci[1], c.group_se, c.threshold,
                  c.unit.c_str(), c.threshold_ci[0], c.threshold_ci[1], model.c_str(), c.n_trials, paper);
    }
    for (const ComparisonSummary& s : report.comparisons)
      std::printf("%s vs %s: threshold ratio %.2f [%.2f, %.2f], p (thresholds) = %.3g, p (functions) = %.3g, p (paired, %d participants) = %.3g\n",
                  s.a.c_str(), s.b.c_str(), s.ratio, s.ratio_ci[0], s.ratio_ci[1], s.p_threshold, s.p_lr, s.participants, s.p_paired);
    for (const auto& c : rows) {
      for (const std::string& flag : c.flags) std::printf("flagged: %s, %s\n", c.id.c_str(), flag.c_str());
      for (const auto& p : c.participants)
        for (const std::string& flag : p.flags) std::printf("flagged: %s, %s: %s\n", c.id.c_str(), p.id.c_str(), flag.c_str());
    }
    for (const ComparisonSummary& s : report.comparisons)
      for (const std::string& why : s.left_out_why) std::printf("left out of %s vs %s's paired test: %s\n", s.a.c_str(), s.b.c_str(), why.c_str());
    std::printf("\n%-12s %-12s %-9s %7s %9s %5s %5s %12s %8s\n", "participant", "session", "state", "trials", "put back", "late", "fast",
                "anticipated", "reshown");
    for (const SessionSummary& s : report.sessions)
      std::printf("%-12s %-12s %-9s %7d %9d %5d %5d %12d %8d\n", s.participant.c_str(), s.session.c_str(), std::string(logging::session_state_name(s.state)).c_str(), s.counts.trials,
                  s.counts.put_backs, s.counts.shown_late, s.counts.fast, s.counts.anticipated, s.counts.reshown);
    for (const LeftOut& l : report.left_out)
      std::fprintf(stderr, "warning: %s: used %d records, left out %d (%s)\n", l.session.c_str(), l.used, l.dropped, l.problem.c_str());
    std::string files;
    for (const std::string& f : report.files) files += (files.empty() ? "" : ", ") + f;
    std::printf("report written to %s (%s)\n", a->out.c_str(), files.c_str());
  });
}

void add_verify_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("verify", "Check every session of a folder: the log's checksums, the manifest's count");
  auto dir = std::make_shared<std::string>();
  cmd->add_option("DIR", *dir, "Folder of session logs")->required();
  cmd->callback([dir] {
    int damaged = 0, trials = 0;
    const std::vector<logging::SessionCheck> checks = check_sessions(*dir);
    for (const logging::SessionCheck& c : checks) {
      const int n = static_cast<int>(c.log.trials.size());
      trials += n;
      if (c.ok()) {
        std::printf("ok       %s: %d trials, %s%s\n", c.dir.string().c_str(), n, std::string(logging::session_state_name(c.manifest.state)).c_str(),
                    c.manifest.repairs.empty() ? "" : " (resumed past a damaged log)");
      } else {
        ++damaged;
        std::printf("DAMAGED  %s: %s\n", c.dir.string().c_str(), c.problem.c_str());
      }
    }
    std::printf("%zu sessions: %zu verify (%d trials), %d damaged\n", checks.size(), checks.size() - damaged, trials, damaged);
    if (damaged) throw CommandError(std::to_string(damaged) + " of " + std::to_string(checks.size()) + " sessions do not verify");
  });
}

}  // namespace

void add_study_commands(CLI::App& app) {
  add_simulate_command(app);
  add_run_command(app);
  add_report_command(app);
  add_verify_command(app);
}

}  // namespace ballistic::experiment
