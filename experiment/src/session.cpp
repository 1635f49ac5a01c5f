#include "ballistic/experiment/session.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cmath>
#include <deque>
#include <memory>
#include <optional>
#include <stdexcept>

#include "ballistic/analysis/bootstrap.h"
#include "ballistic/analysis/metric.h"
#include "ballistic/core/constants.h"
#include "ballistic/core/hash.h"
#include "ballistic/core/random.h"
#include "ballistic/experiment/condition_data.h"
#include "ballistic/staircase/interleave.h"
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
  s.warning = "repaired " + check.problem;
}

}  // namespace

void check_new_participant(const StudyConfig& c, const SessionOptions& o) {
  if (o.resume || o.new_session) return;
  const std::vector<fs::path> existing = logging::sessions(o.out, c.name, o.participant);
  if (existing.empty()) return;
  std::string listed;
  for (const fs::path& dir : existing) {
    std::string state = "no manifest";
    try {
      state = logging::session_state_name(logging::read_manifest(dir / "manifest.json").state);
    } catch (const std::exception&) {
    }
    listed += (listed.empty() ? "" : ", ") + dir.filename().string() + " (" + state + ")";
  }
  char next[32];
  std::snprintf(next, sizeof next, "session-%03zu", existing.size() + 1);
  throw std::runtime_error("participant " + o.participant + " of study " + c.name + " already has sessions in " +
                           existing.front().parent_path().string() + ": " + listed + "; --resume continues the latest, --new-session starts " +
                           next);
}

namespace {

// What refuses a resume unless forced: another seed or config, a log that does not verify.
void check_resumable(const StudyConfig& c, const logging::SessionCheck& check, bool force) {
  const fs::path manifest = check.dir / "manifest.json";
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

void check_before_run(const StudyConfig& c, const SessionOptions& o) {
  if (!logging::valid_participant_id(o.participant))
    throw std::invalid_argument("participant id '" + o.participant + "' may hold only letters, digits, '-' and '_' (1-64 of them)");
  check_new_participant(c, o);
  if (!o.resume) return;
  const auto dir = logging::latest_session(o.out, c.name, o.participant);
  std::error_code ec;
  if (!dir || !fs::exists(*dir / "manifest.json", ec)) return;  // nothing to resume yet: it starts
  const logging::SessionCheck check = logging::check_session(*dir);
  check_resumable(c, check, o.force);
  if (check.manifest.state == logging::SessionState::Complete) {
    char next[32];
    std::snprintf(next, sizeof next, "session-%03zu", logging::sessions(o.out, c.name, o.participant).size() + 1);
    throw std::runtime_error(dir->string() + " is complete (" + std::to_string(check.manifest.trials) +
                             " trials): nothing to resume; --new-session starts " + next);
  }
}

namespace {

// A new session folder, or with o.resume the newest one (checked against the config's seed
// and hash and verified, its torn tail cut off).
OpenSession open_session(const StudyConfig& c, const SessionOptions& o) {
  OpenSession s;
  if (!o.resume) {
    check_new_participant(c, o);
    s.dir = logging::create_session(o.out, c.name, o.participant);
    s.lock = std::make_unique<logging::SessionLock>(s.dir);
    return s;
  }
  auto dir = logging::latest_session(o.out, c.name, o.participant);
  s.dir = dir ? *dir : logging::create_session(o.out, c.name, o.participant);  // nothing yet: start it
  s.lock = std::make_unique<logging::SessionLock>(s.dir);
  const fs::path manifest = s.dir / "manifest.json";
  std::error_code ec;
  if (!fs::exists(manifest, ec)) return s;  // killed before its manifest (and so before any trial): start in place
  s.fresh = false;
  const logging::SessionCheck check = logging::check_session(s.dir);
  check_resumable(c, check, o.force);
  s.manifest = check.manifest;
  if (!check.ok()) repair(s, check);
  else if (check.log.torn) {
    logging::truncate_log(s.dir / "trials.jsonl", check.log.valid_bytes);
    s.warning = check.log.warning;
  }
  s.logged = check.log.trials;
  s.last_crc = check.log.last_crc;
  s.complete = s.manifest.state == logging::SessionState::Complete;
  return s;
}

logging::Manifest new_manifest(const StudyConfig& c, const SessionOptions& o, const Responder& responder, const fs::path& dir) {
  logging::Manifest m;
  m.study = c.name;
  m.participant = o.participant;
  m.session = dir.filename().string();
  m.config = c.text;
  m.config_hash = logging::config_hash(c.text);
  m.seed = c.seed;
  m.program_version = BALLISTIC_VERSION;
  m.git_commit = BALLISTIC_GIT_COMMIT;
  m.mode = o.mode;
  m.display = responder.display();
  m.started = logging::utc_now();
  return m;
}

// A constant-stimulus trial still to come, and how many times it was put back.
struct Queued {
  int condition;
  double level;
  int put_backs = 0;
};

// What runs the test trials: the interleaved staircases and the shuffled fixed-level queue, and
// how many times in a row each controller's trial (and the catch trial) was put back.
struct Schedule {
  std::vector<StaircaseSlot> slots;
  std::optional<staircase::Interleaver> interleaver;
  std::deque<Queued> queue;
  std::vector<int> slot_put_backs;
  int catch_put_backs = 0;

  bool staircases_open() const { return interleaver && !interleaver->finished(); }
  bool finished() const { return !staircases_open() && queue.empty(); }
  // Takes out of the schedule every staircase of condition k.
  void retire_condition(int k) {
    for (std::size_t s = 0; s < slots.size(); ++s)
      if (slots[s].condition == k) interleaver->retire(static_cast<int>(s));
  }
};

Schedule make_schedule(const StudyConfig& c, std::uint64_t participant) {
  Schedule s;
  s.slots = staircase_slots(c);
  std::vector<Queued> fixed;
  for (std::size_t k = 0; k < c.conditions.size(); ++k)
    for (int r = 0; r < c.conditions[k].repeats; ++r)
      for (double l : c.conditions[k].fixed_levels) fixed.push_back({static_cast<int>(k), l});
  std::mt19937_64 shuffle(core::derive_seed(c.seed, {participant + 99}));
  for (std::size_t i = fixed.size(); i > 1; --i) std::swap(fixed[i - 1], fixed[core::uniform_below(shuffle, i)]);
  s.queue.assign(fixed.begin(), fixed.end());
  s.slot_put_backs.assign(s.slots.size(), 0);
  std::vector<staircase::Controller> stairs;
  for (const StaircaseSlot& slot : s.slots) stairs.emplace_back(slot.config);
  if (!stairs.empty()) s.interleaver.emplace(stairs, c.order, core::mix_seed(c.seed + 7 * participant + 1));
  return s;
}

// A catch trial's render mode: the one the conditions use, or, when they use both, either at
// random (a draw only then, so single-mode studies keep their trial sequences).
Render catch_render(const StudyConfig& c, std::mt19937_64& rng) {
  const bool human = std::any_of(c.conditions.begin(), c.conditions.end(), [](const Condition& k) { return k.render == Render::Human; });
  const bool sphere = std::any_of(c.conditions.begin(), c.conditions.end(), [](const Condition& k) { return k.render == Render::Sphere; });
  if (human && sphere) return core::uniform_unit(rng) < 0.5 ? Render::Human : Render::Sphere;
  return sphere ? Render::Sphere : Render::Human;
}

// One trial as planned, before it is shown.
struct Plan {
  Stimulus stimulus;
  int staircase = -1;       // the interleaver's pick, or -1
  bool from_queue = false;  // a constant-stimulus level
  int put_backs = 0;        // how many times this trial was put back already
};

// The next trial of the schedule, drawn from the trial's own generator; nothing once the
// schedule is done (after training).
std::optional<Plan> plan_trial(const StudyConfig& c, const Sources& sources, Schedule& schedule, int index, std::mt19937_64& rng) {
  Plan p;
  Stimulus& s = p.stimulus;
  if (index < c.training_trials) {
    s.kind = core::TrialKind::Training;
    s.condition = &c.conditions[core::uniform_below(rng, c.conditions.size())];
    const bool error = core::uniform_unit(rng) < c.training_error_fraction;
    s.level = error ? s.condition->training_level() : 0.0;
  } else {
    if (schedule.finished()) return std::nullopt;
    const bool open = schedule.staircases_open();
    if (c.task == core::Task::YesNo && core::uniform_unit(rng) < c.catch_proportion) {
      s.kind = core::TrialKind::Catch;
      s.render = catch_render(c, rng);
      p.put_backs = schedule.catch_put_backs;
    } else {
      s.kind = core::TrialKind::Test;
      p.from_queue = !schedule.queue.empty() && (!open || core::uniform_unit(rng) < 0.5);
      if (p.from_queue) {
        s.condition = &c.conditions[schedule.queue.front().condition];
        s.level = schedule.queue.front().level;
        p.put_backs = schedule.queue.front().put_backs;
        schedule.queue.pop_front();
      } else {
        const auto pick = schedule.interleaver->next();
        p.staircase = pick->staircase;
        s.condition = &c.conditions[schedule.slots[p.staircase].condition];
        s.level = pick->level;
        p.put_backs = schedule.slot_put_backs[p.staircase];
      }
    }
  }
  if (s.condition) s.render = s.condition->render;
  s.source = static_cast<int>(core::uniform_below(rng, sources.jumps.size()));
  s.spec = s.condition && s.level > 0 ? s.condition->error_at(s.level) : stimulus::ErrorSpec::none();
  s.spec.deseam = c.deseam;
  if (c.gravity_from_source && s.spec.variety == stimulus::ErrorVariety::Gravity)  // from this source's own gravity
    s.spec.gravity += sources.jumps[s.source].com_fit.gravity - core::kGravity;
  if (c.task == core::Task::TwoInterval && s.kind != core::TrialKind::Catch) s.interval_with_error = core::uniform_unit(rng) < 0.5 ? 1 : 2;
  s.other_source = s.source;
  if (c.different_sources && sources.jumps.size() > 1)  // any source but this one
    s.other_source = static_cast<int>((s.source + 1 + core::uniform_below(rng, sources.jumps.size() - 1)) % sources.jumps.size());
  return p;
}

// A logged trial replays only as the trial this config and seed plan at its place.
void check_replay(const logging::TrialRecord& rec, const Plan& p, const Sources& sources, const fs::path& log, int index) {
  const Stimulus& s = p.stimulus;
  if (rec.index != index || rec.kind != s.kind || rec.staircase != p.staircase || (s.kind == core::TrialKind::Test && rec.level != s.level) ||
      rec.source != sources.names[s.source] || (rec.render && *rec.render != s.render) ||
      rec.other_source.value_or(sources.names[s.source]) != sources.names[s.other_source] ||
      std::abs(rec.error_gravity - (s.spec.variety == stimulus::ErrorVariety::Gravity ? s.spec.gravity : core::kGravity)) > 1e-9)
    throw std::runtime_error(log.string() + ":" + std::to_string(index + 1) + ": the log does not replay under this config and seed");
}

logging::TrialRecord make_record(const StudyConfig& c, const Sources& sources, const Plan& p, const Answer& a, int index,
                                 int test_trials) {
  const Stimulus& s = p.stimulus;
  logging::TrialRecord rec;
  rec.index = index;
  rec.block = test_trials / c.block_trials;
  rec.condition = s.condition ? s.condition->id : "";
  rec.staircase = p.staircase;
  rec.level = s.level;
  rec.level_unit = s.condition ? s.condition->unit() : "";
  rec.error = std::string(stimulus::variety_name(s.spec.variety));
  rec.error_horizontal = s.spec.horizontal;
  rec.error_vertical = s.spec.vertical;
  rec.error_gravity = s.spec.variety == stimulus::ErrorVariety::Gravity ? s.spec.gravity : core::kGravity;
  rec.source = sources.names[s.source];
  if (s.other_source != s.source) rec.other_source = sources.names[s.other_source];
  rec.kind = s.kind;
  rec.interval_with_error = s.interval_with_error;
  // A person's answer faster than min_rt is flagged.
  if (a.reshown) rec.fast = a.reaction_time < c.min_rt;
  // Late frames (and with reject_fast, a fast answer) put a test or catch trial back, up to
  // max_put_backs times; then it counts, and its dropped_frames (or fast) flag it.
  const bool late = a.dropped_frames > 0 && c.repeat_dropped;
  const bool rejected = rec.fast.value_or(false) && c.reject_fast;
  rec.put_back = (late || rejected) && s.kind != core::TrialKind::Training && p.put_backs < c.max_put_backs;
  rec.response = a.response;
  rec.positive = a.positive;
  rec.rating = a.rating;
  rec.reaction_time = a.reaction_time;
  rec.dropped_frames = a.dropped_frames;
  rec.render = s.render;
  if (a.anticipations) rec.anticipations = a.anticipations;
  rec.reshown = a.reshown;
  return rec;
}

// Running fits at the end of a block: a condition whose threshold interval (at the target d')
// is narrower than its stop width retires its staircases.
void retire_converged(const StudyConfig& c, const std::vector<logging::TrialRecord>& logged, Schedule& schedule, int block, int upto) {
  if (!schedule.interleaver) return;
  for (std::size_t k = 0; k < c.conditions.size(); ++k) {
    const Condition& cond = c.conditions[k];
    if (cond.stop_ci_width <= 0) continue;
    TrialRefs so_far;
    for (const auto& r : logged)
      if (r.index <= upto) so_far.push_back(&r);
    try {
      const analysis::Data d = fit_data(so_far, cond, c.task);
      analysis::FitOptions fo;
      fo.family = core::Family::SignalDetection;
      fo.task = c.task;
      const analysis::FitResult f = analysis::fit(d, fo);
      analysis::BootstrapOptions bo;
      bo.samples = c.running_fit_bootstrap;
      bo.seed = core::mix_seed(c.seed + 31 * block + k);
      bo.threads = 1;
      bo.target = analysis::Target::dprime(c.target_dprime);
      const analysis::BootstrapResult b = analysis::bootstrap(d, fo, f, bo);
      if (b.threshold_ci[1] - b.threshold_ci[0] < cond.stop_ci_width) schedule.retire_condition(static_cast<int>(k));
    } catch (const std::exception&) {
      // too little data to fit yet
    }
  }
}

// Hands a test trial's outcome to its controller or queue; true when it counts (not put back).
// A catch trial's answer goes to every controller (QUEST+ learns the false-alarm rate from it).
bool settle(const StudyConfig& c, Schedule& schedule, const Plan& p, const logging::TrialRecord& rec) {
  const Stimulus& s = p.stimulus;
  if (s.kind == core::TrialKind::Catch) {
    schedule.catch_put_backs = rec.put_back ? schedule.catch_put_backs + 1 : 0;
    // A catch trial is a noise trial of the conditions drawn as it was.
    if (schedule.interleaver && !rec.put_back)
      schedule.interleaver->observe(0.0, rec.positive, [&](int slot) {
        return c.conditions[schedule.slots[slot].condition].render == s.render;
      });
    return false;
  }
  if (rec.put_back) {
    if (p.from_queue) {
      schedule.queue.push_back({static_cast<int>(s.condition - c.conditions.data()), s.level, p.put_backs + 1});
    } else {
      schedule.interleaver->put_back();
      ++schedule.slot_put_backs[p.staircase];
    }
    return false;
  }
  if (!p.from_queue) {
    schedule.interleaver->respond(rec.positive);
    schedule.slot_put_backs[p.staircase] = 0;
  }
  return true;
}

// Makes a planned trial's stimulus, asks the responder and returns the trial's record, or
// nothing when the participant quit. Simulated sessions keep a nominal clock, so their logs are
// reproducible byte for byte.
struct Presenter {
  const StudyConfig& c;
  const Sources& sources;
  Responder& responder;
  std::chrono::steady_clock::time_point session_start;  // a resumed session's clock goes on from its last trial
  stimulus::Motion modified{};
  stimulus::StimulusWorkspace workspace{};

  double now() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - session_start).count(); }

  std::optional<logging::TrialRecord> show(Plan& plan, int index, int test_trials, std::mt19937_64& rng) {
    Stimulus& s = plan.stimulus;
    const stimulus::SourceJump& src = sources.jumps[s.source];
    try {
      stimulus::apply_error(src, s.spec, modified, workspace);
    } catch (const std::exception& e) {
      throw std::runtime_error("condition " + (s.condition ? s.condition->id : std::string("catch")) + " level " +
                               std::to_string(s.level) + " on " + sources.names[s.source] + ": " + e.what());
    }
    s.modified = &modified;
    s.unchanged = &sources.jumps[s.other_source].motion;
    const double t0 = responder.simulated() ? index * 3.0 : now();
    const Answer a = responder.respond(s, rng);
    if (a.quit) return std::nullopt;
    logging::TrialRecord rec = make_record(c, sources, plan, a, index, test_trials);
    if (s.spec.variety == stimulus::ErrorVariety::Gravity) {
      try {
        rec.achieved_gravity = analysis::evaluate_metric(modified).g_eff;
      } catch (const std::exception&) {
        // a flight the metric cannot read (too short, or touching the clip's ends): the answer stands without it
      }
    }
    rec.started = t0;
    rec.ended = responder.simulated() ? t0 + 2.5 : now();
    return rec;
  }
};

// The session's end: its counts into the result and the manifest, the log closed (on disk
// before the manifest that vouches for it), the manifest written complete or aborted.
void close_session(OpenSession& session, logging::TrialLog& log, SessionResult& result) {
  const TrialCounts counts = count_trials(session.logged);
  result.trials = counts.trials;
  result.put_backs = counts.put_backs;
  result.shown_late = counts.shown_late;
  result.fast = counts.fast;
  result.anticipated = counts.anticipated;
  result.reshown = counts.reshown;
  result.complete = !result.aborted;
  logging::Manifest& manifest = session.manifest;
  manifest.put_backs = result.put_backs;
  manifest.shown_late = result.shown_late;
  manifest.state = result.aborted ? logging::SessionState::Aborted : logging::SessionState::Complete;
  manifest.ended = logging::utc_now();
  manifest.trials = result.trials;
  manifest.log_crc = logging::crc_hex(log.last_crc());
  log.close();
  logging::write_manifest(session.dir / "manifest.json", manifest);
}

}  // namespace

std::vector<StaircaseSlot> staircase_slots(const StudyConfig& c) {
  std::vector<StaircaseSlot> slots;
  for (std::size_t k = 0; k < c.conditions.size(); ++k) {
    const Condition& cond = c.conditions[k];
    if (!cond.fixed_levels.empty()) continue;
    if (cond.quest) {
      staircase::QuestPlusConfig q = *cond.quest;
      q.seed = core::derive_seed(c.seed, {0x9e57, k});  // the n-best draws
      slots.push_back({static_cast<int>(k), q});
      continue;
    }
    slots.push_back({static_cast<int>(k), cond.staircase});
    if (cond.two_staircases) {
      staircase::StaircaseConfig low = cond.staircase;
      low.start = cond.low_start;
      slots.push_back({static_cast<int>(k), low});
    }
  }
  return slots;
}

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

std::uint64_t participant_stream(std::string_view id) { return core::fnv1a64(id); }

std::mt19937_64 trial_rng(std::uint64_t seed, std::uint64_t participant, int index) {
  return std::mt19937_64(core::mix_seed(seed ^ core::mix_seed(participant * 1000003ULL + 17) ^
                                        core::mix_seed(static_cast<std::uint64_t>(index) + 0x51ULL)));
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
  return s;
}

SessionResult run_session(const StudyConfig& c, const Sources& sources, Responder& responder, const SessionOptions& o) {
  if (!logging::valid_participant_id(o.participant))
    throw std::invalid_argument("participant id '" + o.participant + "' may hold only letters, digits, '-' and '_'");
  if (sources.jumps.empty()) throw std::runtime_error("the study has no source motions");
  OpenSession session = open_session(c, o);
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
  if (session.fresh) {
    manifest = new_manifest(c, o, responder, session.dir);
    manifest.participant_stream = participant_stream(o.participant);
  }
  // A session from before 0.2 records no stream: its draws followed the participant's index.
  const std::uint64_t stream = manifest.participant_stream.value_or(static_cast<std::uint64_t>(o.participant_index));
  manifest.participant_stream = stream;
  manifest.response_scheme = response_scheme_name(c.response);
  manifest.state = logging::SessionState::Running;
  logging::write_manifest(session.dir / "manifest.json", manifest);
  // People's answers are fsync'd one by one; a simulation's log once, at the end (README).
  logging::TrialLog log(session.dir / "trials.jsonl", session.last_crc,
                        responder.simulated() ? logging::Durability::OnClose : logging::Durability::EveryRecord);
  std::vector<logging::TrialRecord>& logged = session.logged;

  Schedule schedule = make_schedule(c, stream);
  const double earlier = logged.empty() ? 0.0 : logged.back().ended;
  Presenter presenter{c, sources, responder,
                      std::chrono::steady_clock::now() - std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                            std::chrono::duration<double>(earlier))};
  int test_trials = 0;
  bool started = false;
  for (int index = 0; index < c.max_trials; ++index) {
    std::mt19937_64 rng = trial_rng(c.seed, stream, index);
    std::optional<Plan> plan = plan_trial(c, sources, schedule, index, rng);
    if (!plan) break;
    const bool replay = index < static_cast<int>(logged.size());
    if (replay) {
      check_replay(logged[index], *plan, sources, session.dir / "trials.jsonl", index);
    } else {
      if (!started && !(started = responder.on_start())) {
        result.aborted = true;
        break;
      }
      std::optional<logging::TrialRecord> rec = presenter.show(*plan, index, test_trials, rng);
      if (!rec) {
        result.aborted = true;
        break;
      }
      log.append(*rec);
      logged.push_back(std::move(*rec));
      if (o.on_trial) o.on_trial(index);
    }
    if (plan->stimulus.kind == core::TrialKind::Training || !settle(c, schedule, *plan, logged[index])) continue;
    if (++test_trials % c.block_trials != 0) continue;
    const int block = test_trials / c.block_trials;
    retire_converged(c, logged, schedule, block, index);
    if (!replay && c.breaks && !responder.on_break(block)) {
      result.aborted = true;
      break;
    }
  }
  close_session(session, log, result);
  if (result.complete) responder.on_end();
  return result;
}

}  // namespace ballistic::experiment
