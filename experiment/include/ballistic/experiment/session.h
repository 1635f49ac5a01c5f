// One participant's session on this machine: the session engine (engine.h) plans each trial,
// the stimulus is generated on the fly and shown to a responder (a person at the display, or a
// simulated observer), and the trial is logged before the next one starts. A session killed at
// any moment resumes from its log to exactly the run it would have been.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <random>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "ballistic/experiment/config.h"
#include "ballistic/experiment/engine.h"
#include "ballistic/logging/log.h"
#include "ballistic/stimulus/perturb.h"
#include "ballistic/stimulus/source_jump.h"

namespace ballistic::experiment {

// Built-in jumps and files of the config, each with its hash, and every level the conditions can
// reach tried on each (check_levels_render). Throws std::runtime_error naming a bad file, or a
// condition, level and source that cannot be shown.
Sources load_sources(const StudyConfig& config);

// A planned trial as shown: its motions, generated for it.
struct Stimulus : PlannedTrial {
  const stimulus::Motion* modified = nullptr;      // the motion with the error (the unchanged one for catch trials)
  const stimulus::Motion* unchanged = nullptr;     // the motion without the error: the source (other_source's)
};

class Responder {
 public:
  virtual ~Responder() = default;
  // Before the first trial shown (the welcome). False: the participant quit.
  virtual bool on_start() { return true; }
  // rng: this trial's own generator (simulated observers draw from it).
  virtual Answer respond(const Stimulus& s, std::mt19937_64& rng) = 0;
  // Between blocks. False: the participant quit.
  virtual bool on_break(int /*block*/) { return true; }
  virtual void on_end() {}
  virtual bool simulated() const { return true; }
  virtual std::string display() const { return "none"; }
};

// Makes each planned trial's stimulus (the appendix routines on its source), asks the responder
// and says when it was shown: s since the session began, on a nominal clock for simulated
// responders (trial i starts at 3 i s and lasts 2.5 s), so their logs are reproducible byte for
// byte; on the steady clock for a person, going on from `earlier` s (a resumed session's last).
class TrialPresenter {
 public:
  TrialPresenter(const Sources& sources, Responder& responder, double earlier = 0);
  // The answer and its presentation, or nothing when the participant quit. Throws
  // std::runtime_error naming the condition, level and source of a stimulus that cannot be made.
  std::optional<std::pair<Answer, Presentation>> show(const PlannedTrial& trial, std::mt19937_64& rng);

 private:
  double now() const;
  const Sources& sources_;
  Responder& responder_;
  std::chrono::steady_clock::time_point session_start_;
  stimulus::Motion modified_{};
  stimulus::StimulusWorkspace workspace_{};
};

// For a gravity error, the shown flight's effective gravity by the metric's eq. 2 (m/s^2); none
// for other errors and for a flight the metric cannot read.
std::optional<double> achieved_gravity(const stimulus::Motion& shown, const stimulus::ErrorSpec& spec);

struct SessionOptions {
  std::filesystem::path out;
  std::string participant;
  int participant_index = 0;   // simulated participants: which one (their observer's traits)
  bool resume = false;
  bool new_session = false;    // a further session for a participant who has one (else refused)
  bool force = false;          // resume even if the config changed
  std::string mode = "simulate";
  std::function<void(int)> on_trial;  // called after every logged trial with its index
};

struct SessionResult {
  std::filesystem::path dir;
  int trials = 0;              // logged, replayed ones included
  int resumed_from = 0;        // trials found in the log
  int put_backs = 0;           // trials shown with late frames and put back
  int shown_late = 0;          // trials that counted although late: after max_put_backs, or with repeat_dropped off
  int fast = 0;                // a person's trials answered faster than min_rt
  int anticipated = 0;         // ... with keys pressed during the stimulus
  int reshown = 0;             // ... whose stimulus was shown again after a pause
  bool complete = false, aborted = false;
  bool cut_short = false;      // stopped at [study] max_trials before its schedule was done (saved as aborted)
  std::string warning;         // e.g. a torn last line that was dropped
};

// How a session's trials went, from its log.
struct TrialCounts {
  int trials = 0;       // logged, put-back ones included
  int put_backs = 0;    // put back (late frames; fast answers with reject_fast)
  int shown_late = 0;   // counted although late (after max_put_backs, or with repeat_dropped off)
  int fast = 0;         // a person's answers faster than min_rt
  int anticipated = 0;  // ... trials with keys pressed during the stimulus
  int reshown = 0;      // ... trials whose stimulus was shown again after a pause
};
TrialCounts count_trials(const std::vector<logging::TrialRecord>& log);

// A new session's manifest: the study's config, seed and hash, this program's version, the
// participant's stream, the answer scheme and the sources' hashes; started now, running.
logging::Manifest begin_manifest(const StudyConfig& config, const Sources& sources, const std::string& participant,
                                 const std::string& session, const std::string& mode, const std::string& display);
// A finished session's manifest: complete (or aborted), its counts, its log's last checksum,
// ended now. Returns the counts (count_trials of the records).
TrialCounts end_manifest(logging::Manifest& manifest, const std::vector<logging::TrialRecord>& records, std::uint32_t last_crc,
                         bool aborted);

// Without resume or new_session, a participant who already has a session is refused: throws
// std::runtime_error naming the sessions (with their states) and the two ways on. Nothing is
// written. run_session checks it too; `run` calls it before it opens the window.
void check_new_participant(const StudyConfig& config, const SessionOptions& options);

// Everything that refuses a person's session, checked before its window opens, changing
// nothing: a bad participant id, an existing participant without resume or new_session, and for
// resume a session run with another seed, config or source motions, a log that does not verify (all unless
// force), or one that is complete. (A session another process holds is refused when it opens.) Throws std::runtime_error
// (std::invalid_argument for the id) with a one-line message.
void check_before_run(const StudyConfig& config, const Sources& sources, const SessionOptions& options);

// Runs (or resumes) a session. Throws std::runtime_error for a log that does not belong to
// this config (hash) or does not replay, std::invalid_argument for a bad participant id.
SessionResult run_session(const StudyConfig& config, const Sources& sources, Responder& responder, const SessionOptions& options);

// Simulated participants: the config's observer (paper, metric or a spec) for each condition.
std::unique_ptr<Responder> make_simulated_responder(const StudyConfig& config, int participant_index);

}  // namespace ballistic::experiment
