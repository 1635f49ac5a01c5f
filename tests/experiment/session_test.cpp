// Sessions through the library: each participant's random streams come from the id (issue 13):
// two ids of one study see different trial sequences, one id the same, and the manifest says
// what seeded them.
#include <unistd.h>

#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "ballistic/experiment/config.h"
#include "ballistic/experiment/session.h"
#include "ballistic/logging/log.h"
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
    seen.push_back(t.kind + " " + t.condition + " " + t.source + " " + std::to_string(t.level));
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

}  // namespace
