#include "ballistic/experiment/session.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <optional>
#include <stdexcept>

#include "ballistic/analysis/bootstrap.h"
#include "ballistic/stimulus/bvh.h"
#include "ballistic/stimulus/synthetic.h"
#include "ballistic/staircase/interleave.h"

namespace ballistic::experiment {
namespace {

namespace fs = std::filesystem;

std::uint64_t mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

double uniform(std::mt19937_64& rng) { return staircase::uniform_unit(rng); }

}  // namespace

std::mt19937_64 trial_rng(std::uint64_t seed, int participant, int index) {
  return std::mt19937_64(mix(seed ^ mix(static_cast<std::uint64_t>(participant) * 1000003ULL + 17) ^
                             mix(static_cast<std::uint64_t>(index) + 0x51ULL)));
}

Sources load_sources(const StudyConfig& c) {
  Sources s;
  for (int i : c.builtin_motions) {
    s.jumps.push_back(prepare_source(builtin_jump(i)));
    char name[32];
    std::snprintf(name, sizeof name, "builtin:jump%02d", i);
    s.names.push_back(name);
  }
  for (const auto& f : c.motion_files) {
    Motion m = read_bvh(f);
    try {
      s.jumps.push_back(prepare_source(std::move(m)));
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
  SessionResult result;

  // Where: a new session folder, or the newest one when resuming.
  logging::Manifest manifest;
  std::vector<logging::TrialRecord> logged;
  const std::string hash = logging::fnv1a_hex(c.text);
  bool fresh = !o.resume;
  if (o.resume) {
    auto dir = logging::latest_session(o.out, c.name, o.participant);
    if (!dir) dir = logging::create_session(o.out, c.name, o.participant);  // nothing yet: start it
    result.dir = *dir;
    std::error_code ec;
    if (!fs::exists(*dir / "manifest.json", ec)) {
      fresh = true;  // killed before its manifest was written (and so before any trial): start in place
    } else {
      manifest = logging::read_manifest(*dir / "manifest.json");
      if (manifest.seed != c.seed && !o.force)
        throw std::runtime_error((*dir / "manifest.json").string() + ": the session was run with seed " +
                                 std::to_string(manifest.seed) + ", not " + std::to_string(c.seed) + "; use --force to resume anyway");
      if (manifest.config_hash != hash && !o.force)
        throw std::runtime_error((*dir / "manifest.json").string() + ": the session was run with another config (hash " +
                                 manifest.config_hash + ", now " + hash + "); use --force to resume anyway");
      logging::RecoveredLog rec = logging::read_log(*dir / "trials.jsonl");
      if (rec.torn) {
        logging::truncate_log(*dir / "trials.jsonl", rec.valid_bytes);
        result.warning = rec.warning;
      }
      logged = std::move(rec.trials);
      result.resumed_from = static_cast<int>(logged.size());
      if (manifest.state == "complete") {
        result.trials = static_cast<int>(logged.size());
        result.complete = true;
        return result;
      }
    }
  } else {
    result.dir = logging::create_session(o.out, c.name, o.participant);
  }
  if (fresh) {
    manifest.study = c.name;
    manifest.participant = o.participant;
    manifest.session = result.dir.filename().string();
    manifest.config = c.text;
    manifest.config_hash = hash;
    manifest.seed = c.seed;
    manifest.program_version = BALLISTIC_VERSION;
    manifest.git_commit = BALLISTIC_GIT_COMMIT;
    manifest.mode = o.mode;
    manifest.display = responder.display();
    manifest.started = logging::utc_now();
  }
  manifest.state = "running";
  logging::write_manifest(result.dir / "manifest.json", manifest);
  logging::TrialLog log(result.dir / "trials.jsonl");

  // Staircases (one or two per condition) and the fixed-level queue.
  std::vector<staircase::Staircase> stairs;
  std::vector<int> stair_condition;
  std::vector<std::pair<int, double>> fixed;  // (condition, level)
  for (std::size_t k = 0; k < c.conditions.size(); ++k) {
    const Condition& cond = c.conditions[k];
    if (!cond.fixed_levels.empty()) {
      for (int r = 0; r < cond.repeats; ++r)
        for (double l : cond.fixed_levels) fixed.push_back({static_cast<int>(k), l});
      continue;
    }
    stairs.emplace_back(cond.staircase);
    stair_condition.push_back(static_cast<int>(k));
    if (cond.two_staircases) {
      auto low = cond.staircase;
      low.start = cond.low_start;
      stairs.emplace_back(low);
      stair_condition.push_back(static_cast<int>(k));
    }
  }
  std::mt19937_64 schedule_rng(mix(c.seed ^ mix(static_cast<std::uint64_t>(o.participant_index) + 99)));
  for (std::size_t i = fixed.size(); i > 1; --i) std::swap(fixed[i - 1], fixed[staircase::uniform_below(schedule_rng, i)]);
  std::deque<std::pair<int, double>> queue(fixed.begin(), fixed.end());
  std::optional<staircase::Interleaver> inter;
  if (!stairs.empty()) inter.emplace(stairs, c.order, mix(c.seed + 7 * o.participant_index + 1));

  Motion modified;
  StimulusWorkspace ws;
  const auto session_start = std::chrono::steady_clock::now();
  int test_trials = 0;
  const auto stop_converged = [&](int block, int upto) {
    // Running fit at the end of a block: a condition whose threshold interval is narrower than
    // its stop width retires its staircases.
    for (std::size_t k = 0; k < c.conditions.size(); ++k) {
      const Condition& cond = c.conditions[k];
      if (cond.stop_ci_width <= 0 || !inter) continue;
      std::vector<double> level;
      std::vector<int> resp;
      for (const auto& r : logged) {
        if (r.put_back || r.index > upto) continue;
        if (r.kind == "test" && r.condition == cond.id) { level.push_back(r.level); resp.push_back(r.positive); }
        if (r.kind == "catch") { level.push_back(0.0); resp.push_back(r.positive); }
      }
      try {
        const analysis::Data d = analysis::Data::trials(level, resp);
        analysis::FitOptions fo;
        fo.family = analysis::Family::SignalDetection;
        fo.task = c.task == Task::TwoInterval ? analysis::Task::TwoInterval : analysis::Task::YesNo;
        const analysis::FitResult f = analysis::fit(d, fo);
        analysis::BootstrapOptions bo;
        bo.samples = c.running_fit_bootstrap;
        bo.seed = mix(c.seed + 31 * block + k);
        bo.threads = 1;
        bo.target = analysis::Target::dprime(c.target_dprime);
        const analysis::BootstrapResult b = analysis::bootstrap(d, fo, f, bo);
        if (b.threshold_ci[1] - b.threshold_ci[0] < cond.stop_ci_width)
          for (std::size_t s = 0; s < stairs.size(); ++s)
            if (stair_condition[s] == static_cast<int>(k)) inter->retire(static_cast<int>(s));
      } catch (const std::exception&) {
        // too little data to fit yet
      }
    }
  };

  for (int index = 0; index < c.max_trials; ++index) {
    const bool replay = index < static_cast<int>(logged.size());
    std::mt19937_64 rng = trial_rng(c.seed, o.participant_index, index);
    Stimulus s;
    int stair = -1;
    bool from_queue = false;
    if (index < c.training_trials) {
      s.kind = "training";
      const int k = static_cast<int>(staircase::uniform_below(rng, c.conditions.size()));
      s.condition = &c.conditions[k];
      const bool error = uniform(rng) < c.training_error_fraction;
      s.level = error ? (s.condition->fixed_levels.empty() ? s.condition->staircase.start : s.condition->fixed_levels.back()) : 0.0;
    } else {
      const bool stairs_open = inter && !inter->finished();
      if (!stairs_open && queue.empty()) break;
      const bool is_catch = c.task == Task::YesNo && uniform(rng) < c.catch_proportion;
      if (is_catch) {
        s.kind = "catch";
      } else {
        s.kind = "test";
        from_queue = !queue.empty() && (!stairs_open || uniform(rng) < 0.5);
        if (from_queue) {
          s.condition = &c.conditions[queue.front().first];
          s.level = queue.front().second;
          queue.pop_front();
        } else {
          const auto pick = inter->next();
          stair = pick->staircase;
          s.condition = &c.conditions[stair_condition[stair]];
          s.level = pick->level;
        }
      }
    }
    s.source = static_cast<int>(staircase::uniform_below(rng, sources.jumps.size()));
    s.spec = s.condition && s.level > 0 ? s.condition->error_at(s.level) : ErrorSpec::none();
    if (c.task == Task::TwoInterval && s.kind != "catch") s.interval_with_error = uniform(rng) < 0.5 ? 1 : 2;

    Answer a;
    logging::TrialRecord rec;
    if (replay) {
      rec = logged[index];
      if (rec.index != index || rec.kind != s.kind || rec.staircase != stair ||
          (s.kind == "test" && rec.level != s.level) || rec.source != sources.names[s.source])
        throw std::runtime_error((result.dir / "trials.jsonl").string() + ":" + std::to_string(index + 1) +
                                 ": the log does not replay under this config and seed");
      a.positive = rec.positive;
    } else {
      const SourceJump& src = sources.jumps[s.source];
      try {
        apply_error(src, s.spec, modified, ws);
      } catch (const std::exception& e) {
        throw std::runtime_error("condition " + (s.condition ? s.condition->id : std::string("catch")) + " level " +
                                 std::to_string(s.level) + " on " + sources.names[s.source] + ": " + e.what());
      }
      s.modified = &modified;
      s.unchanged = &src.motion;
      // Simulated sessions keep a nominal clock, so their logs are reproducible byte for byte.
      const auto now = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - session_start).count(); };
      const double t0 = responder.simulated() ? index * 3.0 : now();
      a = responder.respond(s, rng);
      if (a.quit) {
        result.aborted = true;
        break;
      }
      rec.index = index;
      rec.block = test_trials / c.block_trials;
      rec.condition = s.condition ? s.condition->id : "";
      rec.staircase = stair;
      rec.level = s.level;
      rec.level_unit = s.condition ? s.condition->unit() : "";
      rec.error = std::string(variety_name(s.spec.variety));
      rec.error_horizontal = s.spec.horizontal;
      rec.error_vertical = s.spec.vertical;
      rec.error_gravity = s.spec.variety == ErrorVariety::Gravity ? s.spec.gravity : -9.8;
      rec.source = sources.names[s.source];
      rec.kind = s.kind;
      rec.interval_with_error = s.interval_with_error;
      rec.put_back = a.dropped_frames > 0 && c.repeat_dropped && s.kind == "test";
      rec.response = a.response;
      rec.positive = a.positive;
      rec.rating = a.rating;
      rec.reaction_time = a.reaction_time;
      rec.dropped_frames = a.dropped_frames;
      rec.started = t0;
      rec.ended = responder.simulated() ? t0 + 2.5 : now();
      log.append(rec);
      logged.push_back(rec);
      if (o.on_trial) o.on_trial(index);
    }
    if (s.kind == "test") {
      if (rec.put_back) {
        if (from_queue) queue.push_back({static_cast<int>(s.condition - c.conditions.data()), s.level});
        else inter->put_back();
      } else {
        if (!from_queue) inter->respond(rec.positive);
        ++test_trials;
        if (test_trials % c.block_trials == 0) {
          const int block = test_trials / c.block_trials;
          stop_converged(block, index);
          if (!replay && c.breaks) responder.on_break(block);
        }
      }
    }
  }
  result.trials = static_cast<int>(logged.size());
  result.complete = !result.aborted;
  manifest.state = result.aborted ? "aborted" : "complete";
  manifest.ended = logging::utc_now();
  manifest.trials = result.trials;
  logging::write_manifest(result.dir / "manifest.json", manifest);
  if (result.complete) responder.on_end();
  return result;
}

}  // namespace ballistic::experiment
