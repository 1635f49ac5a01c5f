// Several staircases run side by side in one session (one per condition, or two per condition
// starting high and low), in an order drawn from the session's seeded generator.
#pragma once

#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "ballistic/staircase/staircase.h"

namespace ballistic::staircase {

// Sequential: each unfinished staircase in turn. Random: every unfinished staircase once per
// round, rounds shuffled. FullyRandom: each trial picks any unfinished staircase.
enum class Order { Sequential, Random, FullyRandom };
std::string_view order_name(Order o);   // "sequential", "random", "fully-random"
Order parse_order(std::string_view s);  // throws std::invalid_argument

class Interleaver {
 public:
  Interleaver(std::vector<Staircase> staircases, Order order, std::uint64_t seed);

  struct Pick {
    int staircase;  // index
    double level;
  };
  // The next trial, or nothing once every staircase has finished. Calling next() again before
  // respond() or put_back() returns the same pick.
  std::optional<Pick> next();
  // The response to the pending pick: updates that staircase.
  void respond(bool positive);
  // The pending pick is not used (dropped frames, say): no staircase changes; the same
  // staircase comes back at the end of the current round.
  void put_back();

  // Takes a staircase out of the schedule for good (its condition has converged, say).
  void retire(int staircase);
  bool finished() const;
  const std::vector<Staircase>& staircases() const { return staircases_; }

  std::string to_json() const;                           // whole state, generator included
  static Interleaver from_json(std::string_view json);  // throws std::invalid_argument

 private:
  Interleaver() = default;
  void refill();
  std::vector<Staircase> staircases_;
  Order order_ = Order::Random;
  std::mt19937_64 rng_;
  std::vector<int> round_;       // staircases still to come in this round, front first
  std::optional<int> pending_;
  std::vector<bool> retired_;
  bool open(int i) const { return !staircases_[i].finished() && !retired_[i]; }
};

}  // namespace ballistic::staircase
