// Done-when 2 and 3: saved, restored and replayed staircases continue exactly; interleaving is
// reproducible and a put-back trial changes nothing.
#include <algorithm>
#include <random>

#include <gtest/gtest.h>

#include "ballistic/staircase/interleave.h"
#include "ballistic/staircase/observer.h"

using namespace ballistic::staircase;
using namespace ballistic::core;

namespace {

StaircaseConfig config() {
  StaircaseConfig c;
  c.rule = {3, 1};
  c.start = 0.6;
  c.steps = {0.08, 0.04, 0.02};
  c.step_type = StepType::Linear;
  c.min_level = 0.0;
  c.max_reversals = 14;
  c.initial_one_up_one_down = true;
  return c;
}

const Observer kObserver(PsychometricFunction{Family::Logistic, 0.3, 0.05, 0.5, 0.02});

std::vector<double> run_levels(Staircase s, std::mt19937_64& rng) {
  std::vector<double> levels;
  while (!s.finished()) {
    levels.push_back(s.level());
    s.update(kObserver.respond(s.level(), rng).positive);
  }
  return levels;
}

}  // namespace

TEST(State, SaveRestoreContinuesIdentically) {
  std::mt19937_64 rng(42);
  Staircase s(config());
  for (int i = 0; i < 17; ++i) s.update(kObserver.respond(s.level(), rng).positive);
  const std::string saved = s.to_json();
  std::mt19937_64 rng_a = rng, rng_b = rng;
  const auto uninterrupted = run_levels(s, rng_a);
  const Staircase restored = Staircase::from_json(saved);
  EXPECT_TRUE(restored == s);
  EXPECT_EQ(run_levels(restored, rng_b), uninterrupted);
  EXPECT_FALSE(uninterrupted.empty());
}

TEST(State, ReplayRebuildsTheSameState) {
  std::mt19937_64 rng(5);
  Staircase s(config());
  for (int i = 0; i < 40 && !s.finished(); ++i) s.update(kObserver.respond(s.level(), rng).positive);
  const Staircase replayed = Staircase::replay(config(), s.history());
  EXPECT_TRUE(replayed == s);
  EXPECT_EQ(replayed.to_json(), s.to_json());
  auto tampered = s.history();
  tampered[3].level += 0.01;
  EXPECT_THROW(Staircase::replay(config(), tampered), std::invalid_argument);
  EXPECT_THROW(Staircase::from_json("{\"level\": 1}"), std::invalid_argument);
  EXPECT_THROW(Staircase::from_json("not json"), std::invalid_argument);
}

namespace {
std::vector<Controller> two_per_condition() {
  std::vector<Controller> v;
  for (double start : {0.1, 0.6, 0.15, 0.7}) {
    StaircaseConfig c = config();
    c.start = start;
    c.initial_one_up_one_down = false;
    c.max_reversals = 6;
    v.emplace_back(Staircase(c));
  }
  return v;
}

// Runs an interleaved session; every 7th trial is put back. Returns the schedule.
std::vector<int> schedule(Interleaver& it, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<int> order;
  int n = 0;
  while (auto pick = it.next()) {
    order.push_back(pick->staircase);
    if (++n % 7 == 0) { it.put_back(); continue; }
    it.respond(kObserver.respond(pick->level, rng).positive);
  }
  return order;
}
}  // namespace

TEST(Interleave, SameSeedSameScheduleForEveryOrder) {
  for (Order o : {Order::Sequential, Order::Random, Order::FullyRandom}) {
    Interleaver a(two_per_condition(), o, 99), b(two_per_condition(), o, 99), c(two_per_condition(), o, 100);
    const auto sa = schedule(a, 1), sb = schedule(b, 1), sc = schedule(c, 1);
    EXPECT_EQ(sa, sb) << order_name(o);
    if (o != Order::Sequential) {
      EXPECT_NE(sa, sc) << order_name(o);
    }
    EXPECT_TRUE(a.finished());
    for (const Controller& s : a.controllers()) EXPECT_TRUE(s.finished());
  }
}

TEST(Interleave, RandomOrderVisitsEveryStaircaseOncePerRound) {
  Interleaver it(two_per_condition(), Order::Random, 3);
  std::vector<int> seen;
  for (int i = 0; i < 4; ++i) { seen.push_back(it.next()->staircase); it.respond(true); }
  std::sort(seen.begin(), seen.end());
  EXPECT_EQ(seen, (std::vector<int>{0, 1, 2, 3}));
}

TEST(Interleave, PutBackChangesNoStaircase) {
  Interleaver it(two_per_condition(), Order::Random, 8);
  const auto pick = it.next();
  ASSERT_TRUE(pick);
  const std::vector<Controller> stairs = it.controllers();
  it.put_back();
  for (std::size_t i = 0; i < stairs.size(); ++i) EXPECT_TRUE(stairs[i] == it.controllers()[i]);
  // The same staircase comes back, at the same level, before the round ends.
  bool back = false;
  for (int i = 0; i < 4 && !back; ++i) {
    const auto p = it.next();
    back = p->staircase == pick->staircase && p->level == pick->level;
    it.respond(true);
  }
  EXPECT_TRUE(back);
}

TEST(Interleave, StateRoundTripsMidSession) {
  Interleaver a(two_per_condition(), Order::FullyRandom, 21);
  std::mt19937_64 rng(4);
  for (int i = 0; i < 9; ++i) { auto p = a.next(); a.respond(kObserver.respond(p->level, rng).positive); }
  Interleaver b = Interleaver::from_json(a.to_json());
  EXPECT_EQ(schedule(a, 77), schedule(b, 77));
}

// A staircase and QUEST+ side by side: a put-back changes neither, the same pick comes back,
// catch-trial observations reach QUEST+ alone, and the whole state round-trips.
TEST(Interleave, StaircasesAndQuestPlusShareOneSchedule) {
  QuestPlusConfig q;
  q.stimuli = linear_grid(0.05, 1.5, 30);
  q.threshold.values = linear_grid(0.1, 1.2, 12);
  q.slope.values = {1.0, 2.0, 4.0};
  q.guess.values = {0.1, 0.3};
  q.lapse.values = {0.02};
  q.max_trials = 25;
  std::vector<Controller> controllers = {Staircase(config()), QuestPlus(q)};
  Interleaver it(controllers, Order::Random, 12);
  std::mt19937_64 rng(3);
  int quest_picks = 0, put_backs = 0;
  while (auto pick = it.next()) {
    if (pick->staircase == 1) ++quest_picks;
    if (quest_picks % 5 == 4 && pick->staircase == 1 && put_backs < 3) {
      const std::vector<Controller> before = it.controllers();
      it.put_back();
      ++put_backs;
      EXPECT_TRUE(before == it.controllers());
      const auto again = it.next();  // a round of two: the other one, or this one again
      if (again->staircase == 1) {
        EXPECT_EQ(again->level, pick->level);
      }
      it.respond(kObserver.respond(again->level, rng).positive);
      continue;
    }
    it.respond(kObserver.respond(pick->level, rng).positive);
    if (quest_picks == 10) {
      const int staircase_trials = it.controllers()[0].trials();
      it.observe(0.0, false);  // a catch trial: QUEST+ learns from it, the staircase ignores it
      EXPECT_EQ(it.controllers()[0].trials(), staircase_trials);
      ASSERT_NE(it.controllers()[1].quest_plus(), nullptr);
      EXPECT_FALSE(it.controllers()[1].quest_plus()->history().back().presented);
      const Interleaver copy = Interleaver::from_json(it.to_json());
      EXPECT_EQ(copy.to_json(), it.to_json());
    }
  }
  EXPECT_EQ(put_backs, 3);
  EXPECT_EQ(it.controllers()[1].trials(), 25);
  EXPECT_TRUE(it.controllers()[0].finished());
  Interleaver fresh(controllers, Order::Random, 12);
  ASSERT_TRUE(fresh.next());
  EXPECT_THROW(fresh.observe(0.0, true), std::logic_error);  // a pick is pending
}

// A catch trial of one render mode reaches only the controllers of that mode's conditions.
TEST(Interleave, AnObservationCanGoToSomeControllersOnly) {
  QuestPlusConfig q;
  q.stimuli = linear_grid(0.05, 1.5, 30);
  q.threshold.values = linear_grid(0.1, 1.2, 12);
  q.slope.values = {1.0, 2.0};
  q.guess.values = {0.1, 0.3};
  q.lapse.values = {0.02};
  q.max_trials = 25;
  Interleaver it({QuestPlus(q), QuestPlus(q)}, Order::Random, 5);
  it.observe(0.0, true, [](int controller) { return controller == 1; });
  EXPECT_TRUE(it.controllers()[0].quest_plus()->history().empty());
  ASSERT_EQ(it.controllers()[1].quest_plus()->history().size(), 1u);
  it.observe(0.0, false);  // no filter: every one
  EXPECT_EQ(it.controllers()[0].quest_plus()->history().size(), 1u);
  EXPECT_EQ(it.controllers()[1].quest_plus()->history().size(), 2u);
}
