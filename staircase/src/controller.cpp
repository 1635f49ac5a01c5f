#include "ballistic/staircase/controller.h"

#include <cmath>

namespace ballistic::staircase {

namespace {
template <class... F>
struct Overloaded : F... {
  using F::operator()...;
};
template <class... F>
Overloaded(F...) -> Overloaded<F...>;  // clang before 17 deduces no aggregate templates
}  // namespace

std::string_view method_name(const ControllerConfig& c) { return std::holds_alternative<StaircaseConfig>(c) ? "levitt" : "quest+"; }

Controller::Controller(const ControllerConfig& config)
    : c_(std::visit([](const auto& c) -> std::variant<Staircase, QuestPlus> {
        if constexpr (std::is_same_v<std::decay_t<decltype(c)>, StaircaseConfig>) return Staircase(c);
        else return QuestPlus(c);
      }, config)) {}

double Controller::level() const { return std::visit([](const auto& c) { return c.level(); }, c_); }
void Controller::update(bool positive) { std::visit([&](auto& c) { c.update(positive); }, c_); }
bool Controller::finished() const { return std::visit([](const auto& c) { return c.finished(); }, c_); }
int Controller::trials() const { return std::visit([](const auto& c) { return c.trials(); }, c_); }

void Controller::observe(double level, bool positive) {
  if (auto* q = std::get_if<QuestPlus>(&c_)) q->observe(level, positive);
}

double Controller::threshold() const {
  return std::visit(Overloaded{[](const Staircase& s) {
                                 const Estimate e = s.estimate();
                                 return e.valid() ? e.mean : NAN;
                               },
                               [](const QuestPlus& q) { return q.estimate().level.mean; }},
                    c_);
}

}  // namespace ballistic::staircase
