#include "ballistic/experiment/session.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>

#include "ballistic/analysis/metric.h"
#include "ballistic/core/hash.h"
#include "ballistic/stimulus/bvh.h"
#include "ballistic/stimulus/synthetic.h"

namespace ballistic::experiment {
namespace {

namespace fs = std::filesystem;

// The session's folder (locked against a second writer), its manifest and the trials its log
// already holds.
struct OpenSession {
  fs::path dir;
  std::unique_ptr<logging::SessionLock> lock;
  logging::Manifest manifest;
  std::vector<logging::TrialRecord> logged;
  std::uint32_t last_crc = 0;
  bool fresh = true;     // no manifest yet: a new manifest is written
  bool complete = false; // the log is of a finished session: nothing to run
  std::string warning;
};

// A damaged log, with --force: the original is kept beside it, the log is cut back to the
// records that verify, and the manifest says so; the session then runs the rest again.
void repair(OpenSession& s, const logging::SessionCheck& check) {
  const fs::path log = s.dir / "trials.jsonl";
  fs::path kept = log;
  kept += ".damaged-" + std::to_string(s.manifest.repairs.size() + 1);
  std::error_code ec;
  fs::copy_file(log, kept, fs::copy_options::overwrite_existing, ec);
  if (ec) throw std::runtime_error(kept.string() + ": cannot keep the damaged log (" + ec.message() + ")");
  logging::truncate_log(log, check.log.valid_bytes);
  s.manifest.repairs.push_back(check.problem + " (forced resume: kept the first " + std::to_string(check.log.trials.size()) +
                               " records, the damaged log is " + kept.filename().string() + ")");
  s.manifest.state = logging::SessionState::Running;
  s.warning += (s.warning.empty() ? "" : "; ") + ("repaired " + check.problem);
}

}  // namespace

void check_new_participant(const StudyConfig& c, const SessionOptions& o) {
  if (o.resume || o.new_session) return;
  const std::vector<fs::path> existing = logging::sessions(o.out, c.name, o.participant);
  if (existing.empty()) return;
  std::string listed;
  for (const fs::path& dir : existing) {
    std::string state;
    try {
      state = logging::session_state_name(logging::read_manifest(dir / "manifest.json").state);
    } catch (const std::runtime_error& e) {  // missing or not a manifest: say which
      const std::string what = e.what();
      state = what.substr(what.rfind(": ") + 2);
    }
    listed += (listed.empty() ? "" : ", ") + dir.filename().string() + " (" + state + ")";
  }
  const std::string next = logging::session_name(logging::next_session_number(o.out, c.name, o.participant));
  throw std::runtime_error("participant " + o.participant + " of study " + c.name + " already has sessions in " +
                           existing.front().parent_path().string() + ": " + listed + "; --resume continues the latest, --new-session starts " +
                           next);
}

namespace {

// The lock of a session folder just made; the folder goes again (it is empty) if it cannot be
// locked, so that a failed start leaves no session behind.
std::unique_ptr<logging::SessionLock> lock_new_session(const fs::path& dir) {
  try {
    return std::make_unique<logging::SessionLock>(dir);
  } catch (...) {
    std::error_code ec;
    fs::remove(dir / "lock", ec);
    fs::remove(dir, ec);
    throw;
  }
}

// A session's manifest and log are its own files: one that is a symbolic link is refused before
// anything is read or written (--force included), naming it.
void refuse_links(const fs::path& dir) {
  for (const char* name : {"manifest.json", "trials.jsonl"}) {
    std::error_code ec;
    if (fs::is_symlink(dir / name, ec))
      throw std::runtime_error(logging::link_refused(dir / name));
  }
}

// A session whose manifest is gone but whose log holds trials is never resumed by appending
// (its records would be run again after them): throws, naming both files.
void refuse_log_without_manifest(const fs::path& dir) {
  const logging::RecoveredLog log = logging::read_log(dir / "trials.jsonl");
  if (log.trials.empty() && log.damage.empty() && !log.torn) return;
  throw std::runtime_error((dir / "manifest.json").string() + ": missing, but " + (dir / "trials.jsonl").string() + " holds " +
                           std::to_string(log.trials.size()) + " records; nothing was changed (restore the manifest, or move the "
                           "session folder aside to start again)");
}

// The study's sources by name with their hashes, as a manifest records them.
// A name that repeats (two files called jump.bvh in two folders) is keyed "jump.bvh #2" the
// second time, so that each is pinned.
std::map<std::string, std::string> source_hashes(const Sources& sources) {
  std::map<std::string, std::string> out;
  std::map<std::string, int> seen;
  for (std::size_t i = 0; i < sources.names.size() && i < sources.hashes.size(); ++i) {
    const int n = ++seen[sources.names[i]];
    out[n == 1 ? sources.names[i] : sources.names[i] + " #" + std::to_string(n)] = sources.hashes[i];
  }
  return out;
}

// How the sources differ from those a manifest recorded ("jump01.bvh changed (hash A, now B)",
// "x.bvh is new", "y.bvh is gone"); empty: the same, or a manifest from before source hashes.
std::string changed_sources(const logging::Manifest& m, const Sources& sources) {
  if (!m.source_hashes) return "";
  const std::map<std::string, std::string> now = source_hashes(sources);
  std::string out;
  const auto say = [&](const std::string& what) { out += (out.empty() ? "" : ", ") + what; };
  for (const auto& [name, hash] : *m.source_hashes) {
    const auto it = now.find(name);
    if (it == now.end()) say(name + " is gone");
    else if (it->second != hash) say(name + " changed (hash " + hash + ", now " + it->second + ")");
  }
  for (const auto& [name, hash] : now)
    if (!m.source_hashes->count(name)) say(name + " is new");
  return out;
}

// What refuses a resume unless forced: another seed or config, a changed source motion, a log
// that does not verify.
void check_resumable(const StudyConfig& c, const Sources& sources, const logging::SessionCheck& check, bool force) {
  const fs::path manifest = check.dir / "manifest.json";
  const std::string changed = changed_sources(check.manifest, sources);
  if (!changed.empty() && !force)
    throw std::runtime_error(manifest.string() + ": the source motions changed since the session began: " + changed +
                             "; nothing was changed (--force resumes anyway)");
  const std::string hash = logging::config_hash(c.text);
  if (check.manifest.seed != c.seed && !force)
    throw std::runtime_error(manifest.string() + ": the session was run with seed " + std::to_string(check.manifest.seed) + ", not " +
                             std::to_string(c.seed) + "; use --force to resume anyway");
  if (!logging::config_hash_matches(check.manifest.config_hash, c.text) && !force)
    throw std::runtime_error(manifest.string() + ": the session was run with another config (hash " + check.manifest.config_hash +
                             ", now " + hash + "); use --force to resume anyway");
  if (!check.ok() && !force)
    throw std::runtime_error(check.problem + "; nothing was changed. `ballistic verify` checks every session of a folder; "
                             "--resume --force keeps the records that verify and runs the rest again");
}

}  // namespace

void check_before_run(const StudyConfig& c, const Sources& sources, const SessionOptions& o) {
  if (!logging::valid_participant_id(o.participant))
    throw std::invalid_argument("participant id '" + o.participant + "' may hold only " + std::string(logging::id_rule()));
  check_new_participant(c, o);
  if (!o.resume) return;
  const auto dir = logging::latest_session(o.out, c.name, o.participant);
  if (!dir) return;  // nothing to resume yet: it starts
  std::error_code ec;
  if (!fs::exists(*dir / "manifest.json", ec)) {
    refuse_log_without_manifest(*dir);
    return;  // killed before its manifest: it starts in place
  }
  const logging::SessionCheck check = logging::check_session(*dir);
  check_resumable(c, sources, check, o.force);
  if (check.manifest.state == logging::SessionState::Complete) {
    const std::string next = logging::session_name(logging::next_session_number(o.out, c.name, o.participant));
    throw std::runtime_error(dir->string() + " is complete (" + std::to_string(check.manifest.trials) +
                             " trials): nothing to resume; --new-session starts " + next);
  }
}

namespace {

// A new session folder, or with o.resume the newest one (checked against the config's seed
// and hash and verified, its torn tail cut off).
// A plain start makes session-001 (so two at once cannot both start one), --new-session the
// next number; either way the folder is made exclusively.
OpenSession open_session(const StudyConfig& c, const Sources& sources, const SessionOptions& o) {
  OpenSession s;
  if (!o.resume) {
    check_new_participant(c, o);
    s.dir = logging::create_session(o.out, c.name, o.participant,
                                    o.new_session ? logging::next_session_number(o.out, c.name, o.participant) : 1);
    s.lock = lock_new_session(s.dir);
    return s;
  }
  auto dir = logging::latest_session(o.out, c.name, o.participant);
  s.dir = dir ? *dir : logging::create_session(o.out, c.name, o.participant, 1);  // nothing yet: start it
  s.lock = dir ? std::make_unique<logging::SessionLock>(s.dir) : lock_new_session(s.dir);
  refuse_links(s.dir);
  const fs::path manifest = s.dir / "manifest.json";
  std::error_code ec;
  if (!fs::exists(manifest, ec)) {  // killed before its manifest (and so before any trial): start in place
    refuse_log_without_manifest(s.dir);
    return s;
  }
  s.fresh = false;
  const logging::SessionCheck check = logging::check_session(s.dir);
  check_resumable(c, sources, check, o.force);
  s.manifest = check.manifest;
  if (!check.ok()) repair(s, check);
  if (const std::string changed = changed_sources(check.manifest, sources); !changed.empty()) {  // forced: say so, and keep it
    s.manifest.repairs.push_back("resumed (forced) with changed source motions: " + changed);
    s.warning += (s.warning.empty() ? "" : "; ") + ("the source motions changed since the session began: " + changed);
  }
  else if (check.log.torn) {
    logging::truncate_log(s.dir / "trials.jsonl", check.log.valid_bytes);
    s.warning += (s.warning.empty() ? "" : "; ") + check.log.warning;
  }
  s.logged = check.log.trials;
  s.last_crc = check.log.last_crc;
  s.complete = s.manifest.state == logging::SessionState::Complete;
  return s;
}

}  // namespace

logging::Manifest begin_manifest(const StudyConfig& c, const Sources& sources, const std::string& participant,
                                 const std::string& session, const std::string& mode, const std::string& display) {
  logging::Manifest m;
  m.study = c.name;
  m.participant = participant;
  m.session = session;
  m.config = c.text;
  m.config_hash = logging::config_hash(c.text);
  m.seed = c.seed;
  m.program_version = BALLISTIC_VERSION;
  m.git_commit = BALLISTIC_GIT_COMMIT;
  m.mode = mode;
  m.display = display;
  m.started = logging::utc_now();
  m.participant_stream = participant_stream(participant);
  m.response_scheme = response_scheme_name(c.response);
  m.source_hashes = source_hashes(sources);
  return m;
}

TrialCounts end_manifest(logging::Manifest& m, const std::vector<logging::TrialRecord>& records, std::uint32_t last_crc, bool aborted) {
  const TrialCounts counts = count_trials(records);
  m.put_backs = counts.put_backs;
  m.shown_late = counts.shown_late;
  m.state = aborted ? logging::SessionState::Aborted : logging::SessionState::Complete;
  m.ended = logging::utc_now();
  m.trials = counts.trials;
  m.log_crc = logging::crc_hex(last_crc);
  return counts;
}

std::optional<double> achieved_gravity(const stimulus::Motion& shown, const stimulus::ErrorSpec& spec) {
  if (!stimulus::traits(spec.variety).gravity) return std::nullopt;
  try {
    return analysis::evaluate_metric(shown).g_eff;
  } catch (const std::runtime_error&) {
    return std::nullopt;  // a flight the metric cannot read (too short, or touching the clip's ends)
  }
}

TrialPresenter::TrialPresenter(const Sources& sources, Responder& responder, double earlier)
    : sources_(sources), responder_(responder),
      session_start_(std::chrono::steady_clock::now() -
                     std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(earlier))) {}

double TrialPresenter::now() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - session_start_).count();
}

std::optional<std::pair<Answer, Presentation>> TrialPresenter::show(const PlannedTrial& trial, std::mt19937_64& rng) {
  Stimulus s;
  static_cast<PlannedTrial&>(s) = trial;
  try {
    stimulus::apply_error(sources_.jumps[s.source], s.spec, modified_, workspace_);
  } catch (const std::exception& e) {
    throw std::runtime_error("condition " + (s.condition ? s.condition->id : std::string("catch")) + " level " +
                             std::to_string(s.level) + " on " + sources_.names[s.source] + ": " + e.what());
  }
  s.modified = &modified_;
  s.unchanged = &sources_.jumps[s.other_source].motion;
  Presentation shown;
  shown.started = responder_.simulated() ? s.index * 3.0 : now();
  Answer a = responder_.respond(s, rng);
  if (a.quit) return std::nullopt;
  shown.achieved_gravity = achieved_gravity(modified_, s.spec);
  shown.ended = responder_.simulated() ? shown.started + 2.5 : now();
  return std::pair{std::move(a), shown};
}

namespace {

// The session's end: its counts into the result and the manifest, the log closed (on disk
// before the manifest that vouches for it), the manifest written complete or aborted.
void close_session(OpenSession& session, const std::vector<logging::TrialRecord>& records, logging::TrialLog& log, SessionResult& result) {
  const TrialCounts counts = end_manifest(session.manifest, records, log.last_crc(), result.aborted);
  result.trials = counts.trials;
  result.put_backs = counts.put_backs;
  result.shown_late = counts.shown_late;
  result.fast = counts.fast;
  result.anticipated = counts.anticipated;
  result.reshown = counts.reshown;
  result.complete = !result.aborted;
  log.close();  // on disk before the manifest that vouches for it
  logging::write_manifest(session.dir / "manifest.json", session.manifest);
}

}  // namespace

TrialCounts count_trials(const std::vector<logging::TrialRecord>& log) {
  TrialCounts n;
  n.trials = static_cast<int>(log.size());
  for (const logging::TrialRecord& r : log) {
    n.put_backs += r.put_back;
    n.shown_late += !r.put_back && r.dropped_frames > 0 && r.kind != core::TrialKind::Training;
    n.fast += r.fast.value_or(false);
    n.anticipated += r.anticipations && !r.anticipations->empty();
    n.reshown += r.reshown.value_or(0) > 0;
  }
  return n;
}

Sources load_sources(const StudyConfig& c) {
  Sources s;
  for (int i : c.builtin_motions) {
    s.jumps.push_back(stimulus::prepare_source(stimulus::builtin_jump(i)));
    char name[32];
    std::snprintf(name, sizeof name, "builtin:jump%02d", i);
    s.names.push_back(name);
  }
  for (const auto& f : c.motion_files) {
    stimulus::Motion m = stimulus::read_bvh(f);
    try {
      s.jumps.push_back(stimulus::prepare_source(std::move(m)));
    } catch (const std::exception& e) {
      throw std::runtime_error(f.string() + ": " + e.what());
    }
    s.names.push_back(f.filename().string());
  }
  for (const stimulus::SourceJump& j : s.jumps) s.hashes.push_back(core::hex64(stimulus::motion_hash(j.motion)));
  check_levels_render(c, s);  // nothing the config accepts may fail half-way through a session
  return s;
}

SessionResult run_session(const StudyConfig& c, const Sources& sources, Responder& responder, const SessionOptions& o) {
  if (!logging::valid_participant_id(o.participant))
    throw std::invalid_argument("participant id '" + o.participant + "' may hold only " + std::string(logging::id_rule()));
  if (sources.jumps.empty()) throw std::runtime_error("the study has no source motions");
  OpenSession session = open_session(c, sources, o);
  SessionResult result;
  result.dir = session.dir;
  result.warning = session.warning;
  result.resumed_from = static_cast<int>(session.logged.size());
  if (session.complete) {
    result.trials = result.resumed_from;
    result.complete = true;
    return result;
  }
  logging::Manifest& manifest = session.manifest;
  if (session.fresh) manifest = begin_manifest(c, sources, o.participant, session.dir.filename().string(), o.mode, responder.display());
  // A session from before 0.2 records no stream: its draws followed the participant's index.
  const std::uint64_t stream = manifest.participant_stream.value_or(static_cast<std::uint64_t>(o.participant_index));
  manifest.participant_stream = stream;
  manifest.response_scheme = response_scheme_name(c.response);
  manifest.source_hashes = source_hashes(sources);
  manifest.state = logging::SessionState::Running;
  logging::write_manifest(session.dir / "manifest.json", manifest);
  // People's answers are fsync'd one by one; a simulation's log once, at the end (README).
  logging::TrialLog log(session.dir / "trials.jsonl", session.last_crc,
                        responder.simulated() ? logging::Durability::OnClose : logging::Durability::EveryRecord);

  SessionEngine engine(c, sources, stream);
  for (std::size_t line = 1; line <= session.logged.size(); ++line) {
    try {
      engine.replay(session.logged[line - 1]);
    } catch (const std::runtime_error&) {
      throw std::runtime_error((session.dir / "trials.jsonl").string() + ":" + std::to_string(line) +
                               ": the log does not replay under this config and seed");
    }
  }
  const double earlier = session.logged.empty() ? 0.0 : session.logged.back().ended;
  TrialPresenter presenter(sources, responder, earlier);
  bool started = false;
  while (const PlannedTrial* trial = engine.next()) {
    if (!started && !(started = responder.on_start())) {
      result.aborted = true;
      break;
    }
    const auto shown = presenter.show(*trial, engine.rng());
    if (!shown) {
      result.aborted = true;
      break;
    }
    const Step step = engine.answer(shown->first, shown->second);
    log.append(step.record);
    if (o.on_trial) o.on_trial(step.record.index);
    if (step.block_ended > 0 && c.breaks && !responder.on_break(step.block_ended)) {
      result.aborted = true;
      break;
    }
  }
  if (engine.cut_short()) {  // never complete: saved as aborted, and the command fails
    result.aborted = result.cut_short = true;
    result.warning += std::string(result.warning.empty() ? "" : "; ") + "the session stopped at [study] max_trials = " +
                      std::to_string(c.max_trials) + " before its schedule was done (saved as aborted; raise max_trials)";
  }
  close_session(session, engine.records(), log, result);
  if (result.complete) responder.on_end();
  return result;
}

}  // namespace ballistic::experiment
