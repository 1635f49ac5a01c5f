// Sessions through the library: each participant's random streams come from the id (issue 13):
// two ids of one study see different trial sequences, one id the same, and the manifest says
// what seeded them.
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "ballistic/experiment/config.h"
#include "ballistic/experiment/engine.h"
#include "ballistic/experiment/report.h"
#include "ballistic/experiment/session.h"
#include "ballistic/logging/log.h"
#include "ballistic/stimulus/flight.h"
#include "ballistic/stimulus/source_jump.h"
#include "ballistic/stimulus/synthetic.h"
#include "support.h"

namespace {

namespace fs = std::filesystem;
using namespace ballistic;
using namespace ballistic::experiment;

// Answers as a fixed script of the trial index, as a person at the display would (not simulated).
class ScriptedPerson : public Responder {
 public:
  Answer respond(const Stimulus&, std::mt19937_64&) override {
    Answer a;
    a.positive = n_++ % 3 != 0;
    a.response = a.positive ? "error" : "none";
    a.reaction_time = 0.6;
    return a;
  }
  bool simulated() const override { return false; }

 private:
  int n_ = 0;
};

// What a participant saw: each trial's kind, condition, jump and level.
std::vector<std::string> sequence(const StudyConfig& c, const Sources& sources, const fs::path& out, const std::string& id) {
  ScriptedPerson person;
  SessionOptions o;
  o.out = out;
  o.participant = id;
  o.participant_index = 0;  // as `run` gives every participant
  o.mode = "run";
  const SessionResult r = run_session(c, sources, person, o);
  EXPECT_TRUE(r.complete);
  std::vector<std::string> seen;
  for (const auto& t : logging::read_log(r.dir / "trials.jsonl").trials)
    seen.push_back(std::string(ballistic::core::trial_kind_name(t.kind)) + " " + t.condition + " " + t.source + " " + std::to_string(t.level));
  return seen;
}

TEST(Session, EachParticipantIdHasItsOwnTrialSequence) {
  const StudyConfig c = load_config(ballistic::testing::test_data_dir() / "configs" / "good.toml");
  const Sources sources = load_sources(c);
  const fs::path dir = fs::temp_directory_path() / ("ballistic-session-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const auto alice = sequence(c, sources, dir / "a", "alice");
  const auto bob = sequence(c, sources, dir / "b", "bob");
  const auto alice_again = sequence(c, sources, dir / "c", "alice");
  ASSERT_GT(alice.size(), 100u);
  EXPECT_EQ(alice, alice_again);
  EXPECT_NE(alice, bob);
  // Not merely shifted: most trials differ in their jump or kind.
  int differ = 0;
  for (std::size_t i = 0; i < std::min(alice.size(), bob.size()); ++i) differ += alice[i] != bob[i];
  EXPECT_GT(differ, static_cast<int>(alice.size()) / 2);
  const logging::Manifest ma = logging::read_manifest(dir / "a" / "tiny" / "alice" / "session-001" / "manifest.json");
  const logging::Manifest mb = logging::read_manifest(dir / "b" / "tiny" / "bob" / "session-001" / "manifest.json");
  ASSERT_TRUE(ma.participant_stream && mb.participant_stream);
  EXPECT_EQ(*ma.participant_stream, participant_stream("alice"));
  EXPECT_NE(*ma.participant_stream, *mb.participant_stream);
  EXPECT_EQ(ma.seed, c.seed);
  fs::remove_all(dir);
}

// A display that is always late: every test and catch trial reports dropped frames.
class LateDisplay : public ScriptedPerson {
 public:
  Answer respond(const Stimulus& s, std::mt19937_64& rng) override {
    Answer a = ScriptedPerson::respond(s, rng);
    a.dropped_frames = 3;
    return a;
  }
};

// Each trial is put back at most max_put_backs (2) times, then counts, flagged by its dropped
// frames: the session ends, and the manifest counts both.
TEST(Session, LateFramesPutATrialBackAtMostTwiceThenItCountsFlagged) {
  const StudyConfig c = load_config(ballistic::testing::test_data_dir() / "configs" / "good.toml");
  ASSERT_EQ(c.max_put_backs, 2);
  const Sources sources = load_sources(c);
  const fs::path dir = fs::temp_directory_path() / ("ballistic-late-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  LateDisplay display;
  SessionOptions o;
  o.out = dir;
  o.participant = "late";
  o.mode = "run";
  const SessionResult r = run_session(c, sources, display, o);
  EXPECT_TRUE(r.complete);
  EXPECT_LT(r.trials, c.max_trials);
  const auto log = logging::read_log(r.dir / "trials.jsonl").trials;
  int put_back = 0, late = 0, counted_tests = 0;
  std::map<int, std::vector<const logging::TrialRecord*>> by_staircase;
  for (const auto& t : log) {
    if (t.kind == ballistic::core::TrialKind::Training) continue;
    EXPECT_GT(t.dropped_frames, 0);
    put_back += t.put_back;
    late += !t.put_back;
    if (t.kind == ballistic::core::TrialKind::Test) {
      by_staircase[t.staircase].push_back(&t);
      counted_tests += !t.put_back;
    }
  }
  EXPECT_EQ(counted_tests, 2 * 60);  // both staircases ran their 60 trials
  // On each staircase: put back, put back, counted, at one level, over and over.
  for (const auto& [stair, trials] : by_staircase) {
    ASSERT_EQ(trials.size() % 3, 0u) << stair;
    for (std::size_t i = 0; i < trials.size(); i += 3) {
      EXPECT_TRUE(trials[i]->put_back && trials[i + 1]->put_back && !trials[i + 2]->put_back) << stair << " at " << i;
      EXPECT_EQ(trials[i]->level, trials[i + 2]->level);
      EXPECT_EQ(trials[i + 1]->level, trials[i + 2]->level);
    }
  }
  EXPECT_EQ(r.put_backs, put_back);
  EXPECT_EQ(r.shown_late, late);
  const logging::Manifest m = logging::read_manifest(r.dir / "manifest.json");
  ASSERT_TRUE(m.put_backs && m.shown_late);
  EXPECT_EQ(*m.put_backs, put_back);
  EXPECT_EQ(*m.shown_late, late);
  EXPECT_EQ(m.state, ballistic::logging::SessionState::Complete);
  fs::remove_all(dir);
}

}  // namespace

// Records each trial's error and the height of the shown root half-way through the source's
// flight, where the two seam placements differ.
class SeamWatcher : public ScriptedPerson {
 public:
  struct Seen { stimulus::ErrorVariety variety; stimulus::Deseam deseam; double mid_flight_root_height; };
  Answer respond(const Stimulus& s, std::mt19937_64& rng) override {
    const int root_y = s.modified->skeleton.root_position_columns()[1];
    const stimulus::FlightPhase f = stimulus::detect_flights(*s.unchanged).main();
    seen.push_back({s.spec.variety, s.spec.deseam, s.modified->frame((f.start_frame + f.end_frame) / 2)[root_y]});
    return ScriptedPerson::respond(s, rng);
  }
  std::vector<Seen> seen;
};

// [motions] deseam reaches every stimulus a session shows: the same trials under the two
// placements differ only in the flights of warped (gravity) errors.
TEST(Session, TheStudysSeamPlacementMakesItsStimuli) {
  const fs::path good = ballistic::testing::test_data_dir() / "configs" / "good.toml";
  const fs::path dir = fs::temp_directory_path() / ("ballistic-seam-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  std::map<stimulus::Deseam, std::vector<SeamWatcher::Seen>> by_placement;
  for (const stimulus::Deseam where : {stimulus::Deseam::Paper, stimulus::Deseam::AfterLanding}) {
    StudyConfig c = load_config(good);
    ASSERT_EQ(c.deseam, stimulus::Deseam::Paper);  // the default
    c.deseam = where;
    SeamWatcher watcher;
    SessionOptions o;
    o.out = dir / std::string(stimulus::deseam_name(where));
    o.participant = "p1";
    o.mode = "run";
    ASSERT_TRUE(run_session(c, load_sources(c), watcher, o).complete);
    by_placement[where] = watcher.seen;
  }
  const auto& paper = by_placement[stimulus::Deseam::Paper];
  const auto& after = by_placement[stimulus::Deseam::AfterLanding];
  ASSERT_EQ(paper.size(), after.size());
  int gravity = 0;
  for (std::size_t i = 0; i < paper.size(); ++i) {
    ASSERT_EQ(paper[i].variety, after[i].variety);
    EXPECT_EQ(paper[i].deseam, stimulus::Deseam::Paper);
    EXPECT_EQ(after[i].deseam, stimulus::Deseam::AfterLanding);
    if (paper[i].variety == stimulus::ErrorVariety::Gravity) {
      ++gravity;
      EXPECT_GT(std::abs(paper[i].mid_flight_root_height - after[i].mid_flight_root_height), 1e-5) << "trial " << i;
    } else {
      EXPECT_EQ(paper[i].mid_flight_root_height, after[i].mid_flight_root_height) << "trial " << i;
    }
  }
  EXPECT_GT(gravity, 10);
  fs::remove_all(dir);
}

namespace {

// Two jumps that fall under gravities other than -9.8 at the centre of mass, as captured ones
// do (the CMU clips: -9.5 to -10.2).
Sources two_sources_of_their_own_gravity() {
  Sources s;
  for (const double g : {-9.4, -10.1}) {
    stimulus::SyntheticJumpParams p = stimulus::builtin_jump_params()[0];
    p.gravity = g;
    s.jumps.push_back(stimulus::prepare_source(stimulus::synthetic_jump(p)));
    s.names.push_back("g" + std::to_string(g));
  }
  return s;
}

// A person's session of participant p1 into `out`, answered by `who`: its log.
std::vector<logging::TrialRecord> run_person(const StudyConfig& c, const Sources& sources, const fs::path& out, Responder& who) {
  SessionOptions o;
  o.out = out;
  o.participant = "p1";
  o.mode = "run";
  const SessionResult r = run_session(c, sources, who, o);
  EXPECT_TRUE(r.complete);
  return logging::read_log(r.dir / "trials.jsonl").trials;
}

std::vector<logging::TrialRecord> run_scripted(const StudyConfig& c, const Sources& sources, const fs::path& out) {
  ScriptedPerson person;
  return run_person(c, sources, out, person);
}

}  // namespace

// [motions] gravity_levels: by default a level is measured from -9.8 (Table 2's constant); from
// the source, the constant is the source's own centre-of-mass gravity +- the level. Either way
// the log has the shown flight's effective gravity (eq. 2), which is the constant asked for when
// the flight stays ballistic.
TEST(Session, GravityLevelsAreFromTheConstantOrFromEachSource) {
  const fs::path dir = fs::temp_directory_path() / ("ballistic-gravity-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const Sources sources = two_sources_of_their_own_gravity();
  std::map<std::string, double> own;
  for (std::size_t i = 0; i < sources.jumps.size(); ++i) own[sources.names[i]] = sources.jumps[i].com_fit.gravity;
  EXPECT_NEAR(own["g-9.400000"], -9.4, 0.02);
  for (const bool from_source : {false, true}) {
    StudyConfig c = load_config(ballistic::testing::test_data_dir() / "configs" / "good.toml");
    EXPECT_FALSE(c.gravity_from_source);  // the default
    c.gravity_from_source = from_source;
    c.deseam = stimulus::Deseam::AfterLanding;
    int gravity = 0;
    for (const auto& t : run_scripted(c, sources, dir / (from_source ? "source" : "constant"))) {
      if (t.error != "gravity") {
        EXPECT_FALSE(t.achieved_gravity) << t.index;
        continue;
      }
      ++gravity;
      const double from = from_source ? own[t.source] : -9.8;  // G_incr: more negative
      EXPECT_NEAR(t.error_gravity, from - t.level, 1e-9) << t.index;
      ASSERT_TRUE(t.achieved_gravity) << t.index;
      // eq. 2 reads velocities over the flight's first and last tenths: within 5 % even for the
      // short flights under -17 m/s^2.
      EXPECT_NEAR(*t.achieved_gravity, t.error_gravity, 0.05 * std::abs(t.error_gravity)) << t.index;
    }
    EXPECT_GT(gravity, 30);
  }
  fs::remove_all(dir);
}

// [task] intervals = "different-sources": the interval without the error shows another source,
// named in the log; by default both intervals show one source and the field is absent.
TEST(Session, TwoIntervalTrialsCanShowDifferentSources) {
  const fs::path dir = fs::temp_directory_path() / ("ballistic-sources-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  StudyConfig c = load_config(ballistic::testing::test_data_dir() / "configs" / "good.toml");
  c.task = core::Task::TwoInterval;
  c.response = ResponseScheme::TwoInterval;
  c.catch_proportion = 0;
  const Sources sources = load_sources(c);
  ASSERT_EQ(sources.jumps.size(), 2u);
  for (const auto& t : run_scripted(c, sources, dir / "same")) EXPECT_FALSE(t.other_source) << t.index;
  c.different_sources = true;
  struct Watcher : Responder {
    const Sources* sources = nullptr;
    int different = 0, shown = 0;
    Answer respond(const Stimulus& s, std::mt19937_64&) override {
      ++shown;  // the interval without the error shows the other source's motion
      different += s.unchanged == &sources->jumps[s.other_source].motion && s.other_source != s.source;
      Answer a;
      a.positive = true;
      a.response = "1";
      return a;
    }
    bool simulated() const override { return false; }
  } watcher;
  watcher.sources = &sources;
  const std::vector<logging::TrialRecord> log = run_person(c, sources, dir / "different", watcher);
  EXPECT_EQ(watcher.different, watcher.shown);
  for (const auto& t : log) {
    ASSERT_TRUE(t.other_source) << t.index;
    EXPECT_NE(*t.other_source, t.source) << t.index;
  }
  fs::remove_all(dir);
}

namespace {

fs::path example(const char* name) { return fs::path(BALLISTIC_SOURCE_DIR) / "examples" / name; }

// A whole session driven through the engine alone, as a simulated participant: each planned
// trial's stimulus made here, answered by the study's simulated observer, on the nominal clock
// of simulated sessions. No display, no files.
std::vector<logging::TrialRecord> drive_engine(SessionEngine& engine, const StudyConfig& c, const Sources& sources, int participant) {
  const std::unique_ptr<Responder> responder = make_simulated_responder(c, participant);
  stimulus::Motion modified;
  stimulus::StimulusWorkspace workspace;
  int blocks = 0;
  while (const PlannedTrial* t = engine.next()) {
    Stimulus s;
    static_cast<PlannedTrial&>(s) = *t;
    stimulus::apply_error(sources.jumps[s.source], s.spec, modified, workspace);
    s.modified = &modified;
    s.unchanged = &sources.jumps[s.other_source].motion;
    const Answer a = responder->respond(s, engine.rng());
    const Step step = engine.answer(a, {t->index * 3.0, t->index * 3.0 + 2.5, std::nullopt});
    EXPECT_EQ(step.record.index, static_cast<int>(engine.records().size()) - 1);
    blocks += step.block_ended > 0;
  }
  EXPECT_TRUE(engine.done());
  EXPECT_GT(blocks, 0);
  EXPECT_THROW(engine.answer(Answer{}, {}), std::logic_error);
  return engine.records();
}

// The log `simulate` writes for participant `participant` (as its sim-NNN) of the study.
std::vector<logging::TrialRecord> simulated_log(const StudyConfig& c, const Sources& sources, const fs::path& out, int participant,
                                                const std::string& id) {
  const std::unique_ptr<Responder> responder = make_simulated_responder(c, participant);
  SessionOptions o;
  o.out = out;
  o.participant = id;
  o.participant_index = participant;
  const SessionResult r = run_session(c, sources, *responder, o);
  EXPECT_TRUE(r.complete);
  return logging::read_log(r.dir / "trials.jsonl").trials;
}

}  // namespace

// The engine alone, driven through a whole yes/no session (two render modes, training, catch
// trials) and a whole 2AFC one, plans and records exactly the trials `simulate` logs for the
// same seed and participant; replaying those records through a new engine ends it where the
// session ended, and a record changed in its level or source does not replay.
TEST(Engine, DrivenDirectlyItGivesTheTrialsOfSimulate) {
  const fs::path dir = fs::temp_directory_path() / ("ballistic-engine-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  for (const char* name : {"human-vs-sphere-yesno.toml", "human-vs-sphere.toml"}) {
    SCOPED_TRACE(name);
    const StudyConfig c = load_config(example(name));
    const Sources sources = load_sources(c);
    const int participant = 2;
    SessionEngine engine(c, sources, participant_stream("sim-003"));
    const std::vector<logging::TrialRecord> driven = drive_engine(engine, c, sources, participant);
    const std::vector<logging::TrialRecord> logged = simulated_log(c, sources, dir / name, participant, "sim-003");
    ASSERT_GT(driven.size(), 100u);
    ASSERT_EQ(driven.size(), logged.size());
    int catches = 0, two_interval = 0;
    for (std::size_t i = 0; i < driven.size(); ++i) {
      EXPECT_EQ(logging::to_json_line(driven[i]), logging::to_json_line(logged[i])) << "trial " << i;
      catches += driven[i].kind == core::TrialKind::Catch;
      two_interval += driven[i].interval_with_error > 0;
    }
    EXPECT_EQ(catches > 0, c.task == core::Task::YesNo);
    EXPECT_EQ(two_interval > 0, c.task == core::Task::TwoInterval);

    SessionEngine again(c, sources, participant_stream("sim-003"));
    for (const logging::TrialRecord& r : logged) again.replay(r);
    EXPECT_TRUE(again.done());
    EXPECT_EQ(again.records().size(), logged.size());
    std::size_t test = 0;
    while (logged[test].kind != core::TrialKind::Test) ++test;
    for (int change = 0; change < 2; ++change) {
      SessionEngine replayed(c, sources, participant_stream("sim-003"));
      for (std::size_t i = 0; i < test; ++i) replayed.replay(logged[i]);
      logging::TrialRecord bad = logged[test];
      if (change == 0) bad.level += 0.01;
      else bad.source = bad.source == sources.names[0] ? sources.names[1] : sources.names[0];
      EXPECT_THROW(replayed.replay(bad), std::runtime_error) << "change " << change;
    }
  }
  fs::remove_all(dir);
}

// The running fit (which may retire a condition's staircases) and the report fit the same data:
// a yes/no study with catch trials drawn as the character and as the sphere gives each
// condition its test trials and the catch trials of its own render mode, in both.
TEST(Engine, TheRunningFitAndTheReportFitTheSameData) {
  const fs::path dir = fs::temp_directory_path() / ("ballistic-engine-data-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const StudyConfig c = load_config(example("human-vs-sphere-yesno.toml"));
  const Sources sources = load_sources(c);
  SessionEngine engine(c, sources, participant_stream("sim-001"));
  const std::vector<logging::TrialRecord> records = drive_engine(engine, c, sources, 0);
  simulated_log(c, sources, dir, 0, "sim-001");
  const Report report = summarise_study(dir);
  ASSERT_EQ(report.conditions.size(), 2u);
  std::map<core::Render, int> catches;
  for (const auto& r : records) catches[*r.render] += r.kind == core::TrialKind::Catch && !r.put_back;
  ASSERT_GT(catches[core::Render::Human], 20);
  ASSERT_GT(catches[core::Render::Sphere], 20);
  for (int k = 0; k < 2; ++k) {
    const ConditionSummary& summary = report.conditions[k];
    const analysis::Data running = engine.running_fit_data(k);
    SCOPED_TRACE(summary.id);
    EXPECT_EQ(summary.catch_trials, catches[c.conditions[k].render]);
    EXPECT_EQ(running.total(), summary.n_trials + summary.catch_trials);
    ASSERT_EQ(running.level.front(), 0.0);
    EXPECT_EQ(running.n.front(), summary.catch_trials);
    EXPECT_NEAR(running.k.front(), summary.false_alarm_rate * summary.catch_trials, 1e-9);
  }
  fs::remove_all(dir);
}
