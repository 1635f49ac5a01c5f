// Several controllers (staircases or QUEST+) run side by side in one session (one per condition,
// or two per condition starting high and low), in an order drawn from the session's seeded
// generator.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "ballistic/staircase/controller.h"

namespace ballistic::staircase {

// Sequential: each unfinished controller in turn. Random: every unfinished controller once per
// round, rounds shuffled. FullyRandom: each trial picks any unfinished controller.
enum class Order { Sequential, Random, FullyRandom };
std::string_view order_name(Order o);   // "sequential", "random", "fully-random"
Order parse_order(std::string_view s);  // throws std::invalid_argument

class Interleaver {
 public:
  Interleaver(std::vector<Controller> controllers, Order order, std::uint64_t seed);

  struct Pick {
    int staircase;  // the controller's index
    double level;
  };
  // The next trial, or nothing once every controller has finished. Calling next() again before
  // respond() or put_back() returns the same pick.
  std::optional<Pick> next();
  // The response to the pending pick: updates that controller.
  void respond(bool positive);
  // The pending pick is not used (dropped frames, say): no controller changes; the same
  // controller comes back at the end of the current round.
  void put_back();
  // A response no controller asked for (a yes/no catch trial at level 0), handed to every
  // controller (Controller::observe), or only to those for which `to(index)` is true. Throws
  // std::logic_error while a pick is pending.
  void observe(double level, bool positive, const std::function<bool(int)>& to = {});

  // Takes a controller out of the schedule for good (its condition has converged, say).
  void retire(int controller);
  bool finished() const;
  const std::vector<Controller>& controllers() const { return controllers_; }

  std::string to_json() const;                           // whole state, generator included
  static Interleaver from_json(std::string_view json);  // throws std::invalid_argument

 private:
  Interleaver() = default;
  void refill();
  std::vector<Controller> controllers_;
  Order order_ = Order::Random;
  std::mt19937_64 rng_;
  std::vector<int> round_;       // staircases still to come in this round, front first
  std::optional<int> pending_;
  std::vector<bool> retired_;
  bool open(int i) const { return !controllers_[i].finished() && !retired_[i]; }
};

}  // namespace ballistic::staircase
