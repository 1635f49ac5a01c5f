// The session engine: one participant's session as a state machine with no display and no disk
// in it. Given the study config, its sources, the participant's stream and the records so far,
// it says what the next trial is (condition, level, error, source, interval order, render
// mode), takes the answer and says when the session is done. `run` and `simulate` drive it with
// a presenter and the log; a server can drive it with HTTP and a database.
//
//   SessionEngine engine(config, sources, participant_stream("p01"));
//   for (const logging::TrialRecord& r : logged) engine.replay(r);  // the log so far, checked
//   while (const PlannedTrial* t = engine.next()) {
//     Answer a = ...;                                  // shown and answered, from engine.rng()
//     const Step step = engine.answer(a, {started, ended, achieved_gravity});
//     store(step.record);                              // then a break if step.block_ended
//   }
//
// The same config, sources and stream plan the same trials, so replaying a log through the
// engine rebuilds the session's state exactly: that is what resuming rests on.
#pragma once

#include <cstdint>
#include <deque>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "ballistic/analysis/fit.h"
#include "ballistic/experiment/config.h"
#include "ballistic/logging/log.h"
#include "ballistic/staircase/interleave.h"
#include "ballistic/stimulus/source_jump.h"

namespace ballistic::experiment {

// The source motions of a study, prepared once (load_sources reads them).
struct Sources {
  std::vector<stimulus::SourceJump> jumps;
  std::vector<std::string> names;
  std::vector<std::string> hashes;  // core::hex64 of stimulus::motion_hash of each motion as read
};

// One trial as the engine plans it, before it is shown.
struct PlannedTrial {
  int index = 0;                          // 0, 1, 2 ... in presentation order, put-back trials included
  core::TrialKind kind = core::TrialKind::Test;
  const Condition* condition = nullptr;   // null for catch trials
  double level = 0;                       // magnitude in the condition's unit
  stimulus::ErrorSpec spec;               // what the stimulus generator is given
  int source = 0;                         // index into Sources
  int other_source = 0;                   // 2AFC: the source of the interval without the error (config.different_sources)
  int interval_with_error = 0;            // 2AFC: 1 or 2; 0 for yes/no and catch trials
  // How it is drawn: its condition's mode; a catch trial, one of the modes the conditions use
  // (drawn at random when they use both), so each mode has its own noise trials.
  Render render = Render::Human;
  int staircase = -1;                     // the adaptive controller that chose the level, or -1
  int put_backs = 0;                      // how many times this trial was put back already
  bool from_queue = false;                // a fixed level (constant stimuli)
};

// A participant's answer to a trial.
struct Answer {
  bool positive = false;     // correct (2AFC) or "error" (yes/no)
  std::string response;
  int rating = -1;           // 0-9 on the paper's scale, -1 without ratings
  double reaction_time = 0;  // s from stimulus offset to the deciding key
  int dropped_frames = 0;
  bool quit = false;         // the participant stopped the session (the trial is not logged)
  // A person's: keys pressed during the stimulus, and how often it was shown again after a pause.
  std::optional<std::vector<logging::KeyEvent>> anticipations;
  std::optional<int> reshown;
  std::optional<logging::FrameStats> frames;  // a browser's: the stimulus' refreshes
};

// When a trial was shown (s since the session began) and, for a gravity error, the shown
// flight's effective gravity by the metric's eq. 2 (m/s^2; none where the metric cannot read it).
struct Presentation {
  double started = 0, ended = 0;
  std::optional<double> achieved_gravity;
};

// What an answer did: the trial's record, to be stored before the next trial (the engine's own,
// valid until its next answer or replay), and the block that it ended (0: none), after which a
// person may take a break.
struct Step {
  const logging::TrialRecord& record;
  int block_ended = 0;
};

// The adaptive controllers of a session, in the interleaver's order: one per staircase or QUEST+
// condition, two (the second starting at low_start) for a condition with low_start.
struct StaircaseSlot {
  int condition;  // index into StudyConfig::conditions
  staircase::ControllerConfig config;
};
std::vector<StaircaseSlot> staircase_slots(const StudyConfig& config);

// The error spec a trial of condition `k` (null: a catch trial) at `level` gets on `source`: the
// condition's, with the study's deseam and, with gravity_levels = "from-source", the source's
// own gravity in place of 9.81 m/s^2.
stimulus::ErrorSpec trial_spec(const StudyConfig& config, const Condition* k, double level, const stimulus::SourceJump& source);

// The levels condition k can present: its fixed levels or QUEST+ stimuli, or its staircase's
// start (and low_start) with 9 levels spread evenly over [min, max], both ends included.
std::vector<double> reachable_levels(const Condition& k);

// Makes every reachable level of every condition on every source, as a trial would, before
// anything is shown or written. Throws std::runtime_error naming the condition, level and source
// of the first that cannot be made ("condition V_up: level 1.5 m/s on builtin:jump03 cannot be
// shown: ...").
void check_levels_render(const StudyConfig& config, const Sources& sources);


// What seeds a participant's streams (trial order, jumps, intervals): core::fnv1a64 of the id,
// so two ids see different sequences and one id the same. The manifest records it.
std::uint64_t participant_stream(std::string_view participant_id);

// A generator for trial `index` of the participant whose stream is `participant` in a study
// seeded `seed`.
std::mt19937_64 trial_rng(std::uint64_t seed, std::uint64_t participant, int index);

class SessionEngine {
 public:
  // `config` and `sources` must outlive the engine. Throws std::invalid_argument for no sources.
  SessionEngine(const StudyConfig& config, const Sources& sources, std::uint64_t participant_stream);
  SessionEngine(const SessionEngine&) = delete;
  SessionEngine& operator=(const SessionEngine&) = delete;

  // The trial to show next (the same one until it is answered), or null when the session is done.
  const PlannedTrial* next();
  // The generator a simulated observer draws its answer to the trial next() gave from:
  // core::answer_rng of the study's seed, the participant's stream and the trial's index, apart
  // from the plan's draws, so that a browser's simulated participant answers as simulate does.
  std::mt19937_64& rng() { return answer_rng_; }
  // Takes the answer to the trial next() gave. Throws std::logic_error when there is none.
  Step answer(const Answer& answer, const Presentation& shown);
  // Takes a logged record as the answer to the next trial. Throws std::runtime_error ("trial N
  // does not replay...") when the record is not the trial this config, seed and stream plan there.
  Step replay(const logging::TrialRecord& record);

  bool done() { return next() == nullptr; }
  // The session ended at [study] max_trials before its schedule was done: it is not complete.
  bool cut_short() const { return cut_short_; }
  const std::vector<logging::TrialRecord>& records() const { return records_; }
  // The data the running fit of condition k is made of: fit_data of the records so far.
  analysis::Data running_fit_data(int k) const;

 private:
  // A constant-stimulus trial still to come, and how many times it was put back.
  struct Queued {
    int condition;
    double level;
    int put_backs = 0;
  };

  void plan();
  bool staircases_open() const { return interleaver_ && !interleaver_->finished(); }
  bool schedule_finished() const { return !staircases_open() && queue_.empty(); }
  void pick_test_level(PlannedTrial& t);
  logging::TrialRecord make_record(const Answer& a, const Presentation& shown) const;
  Step settle(logging::TrialRecord record);
  bool settle_test(const logging::TrialRecord& record);
  void retire_converged(int block);

  const StudyConfig& config_;
  const Sources& sources_;
  std::uint64_t stream_;
  std::vector<StaircaseSlot> slots_;
  std::optional<staircase::Interleaver> interleaver_;
  std::deque<Queued> queue_;
  std::vector<int> slot_put_backs_;  // how many times in a row each controller's trial was put back
  int catch_put_backs_ = 0;          // ... and the catch trial
  std::vector<logging::TrialRecord> records_;
  int test_trials_ = 0;              // counted test trials so far (blocks are made of them)
  std::optional<PlannedTrial> planned_;
  bool finished_ = false;
  bool cut_short_ = false;
  std::mt19937_64 rng_;         // the plan's draws
  std::mt19937_64 answer_rng_;  // the answer's
};

}  // namespace ballistic::experiment
