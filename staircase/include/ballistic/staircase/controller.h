// One adaptive controller behind one value type: a Levitt staircase or QUEST+. Interleavers and
// sessions hold these, so every method runs, logs, resumes and is put back the same way.
#pragma once

#include <string>
#include <string_view>
#include <variant>

#include "ballistic/staircase/quest_plus.h"
#include "ballistic/staircase/staircase.h"

namespace ballistic::staircase {

using ControllerConfig = std::variant<StaircaseConfig, QuestPlusConfig>;
std::string_view method_name(const ControllerConfig& c);  // "levitt" or "quest+"

class Controller {
 public:
  Controller(Staircase s) : c_(std::move(s)) {}  // NOLINT: a staircase is a controller
  Controller(QuestPlus q) : c_(std::move(q)) {}  // NOLINT: so is QUEST+
  explicit Controller(const ControllerConfig& config);

  double level() const;          // the level to present next
  void update(bool positive);    // the response at level()
  // A response at a level the controller did not choose (a yes/no catch trial at level 0):
  // QUEST+ takes it into its posterior, a staircase ignores it.
  void observe(double level, bool positive);
  bool finished() const;
  int trials() const;
  // The threshold estimate, level units: the staircase's reversal mean, or the posterior mean
  // of QUEST+'s target level; NaN while there is none.
  double threshold() const;

  const Staircase* staircase() const { return std::get_if<Staircase>(&c_); }   // null for QUEST+
  const QuestPlus* quest_plus() const { return std::get_if<QuestPlus>(&c_); }  // null for a staircase

  // {"method": "levitt" | "quest+", "state": ...}; throws std::invalid_argument on malformed JSON.
  std::string to_json() const;
  static Controller from_json(std::string_view json);
  friend bool operator==(const Controller&, const Controller&) = default;

 private:
  std::variant<Staircase, QuestPlus> c_;
};

}  // namespace ballistic::staircase
