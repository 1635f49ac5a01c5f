#include "ballistic/staircase/interleave.h"

#include <stdexcept>

#include "ballistic/core/names.h"
#include "ballistic/core/random.h"

namespace ballistic::staircase {

namespace {
constexpr core::NameTable<Order, 3> kOrderNames{
    {{Order::Sequential, "sequential"}, {Order::Random, "random"}, {Order::FullyRandom, "fully-random"}}};
}  // namespace

std::string_view order_name(Order o) { return core::name_of(kOrderNames, o); }
Order parse_order(std::string_view s) { return core::parse_name(kOrderNames, s, "order"); }

Interleaver::Interleaver(std::vector<Controller> controllers, Order order, std::uint64_t seed)
    : controllers_(std::move(controllers)), order_(order), rng_(seed) {
  if (controllers_.empty()) throw std::invalid_argument("interleaver: no controllers");
  retired_.assign(controllers_.size(), false);
}

void Interleaver::retire(int i) {
  if (i < 0 || i >= static_cast<int>(controllers_.size())) throw std::invalid_argument("interleaver: no such controller");
  retired_[i] = true;
}

bool Interleaver::finished() const {
  for (std::size_t i = 0; i < controllers_.size(); ++i)
    if (open(static_cast<int>(i))) return false;
  return true;
}

void Interleaver::refill() {
  const int n = static_cast<int>(controllers_.size());
  round_.clear();
  if (order_ == Order::FullyRandom) {
    std::vector<int> candidates;
    for (int i = 0; i < n; ++i) if (open(i)) candidates.push_back(i);
    if (!candidates.empty()) round_.push_back(candidates[core::uniform_below(rng_, candidates.size())]);
    return;
  }
  for (int i = 0; i < n; ++i)
    if (open(i)) round_.push_back(i);
  if (order_ == Order::Random)  // Fisher-Yates with the portable draw
    for (std::size_t i = round_.size(); i > 1; --i) std::swap(round_[i - 1], round_[core::uniform_below(rng_, i)]);
}

std::optional<Interleaver::Pick> Interleaver::next() {
  if (!pending_) {
    // Drop controllers that finished since the round was drawn.
    while (!round_.empty() && !open(round_.front())) round_.erase(round_.begin());
    if (round_.empty()) refill();
    if (round_.empty()) return std::nullopt;
    pending_ = round_.front();
    round_.erase(round_.begin());
  }
  return Pick{*pending_, controllers_[*pending_].level()};
}

void Interleaver::respond(bool positive) {
  if (!pending_) throw std::logic_error("interleaver: respond() without a pending trial");
  controllers_[*pending_].update(positive);
  pending_.reset();
}

void Interleaver::observe(double level, bool positive, const std::function<bool(int)>& to) {
  if (pending_) throw std::logic_error("interleaver: observe() while a pick is pending");
  for (std::size_t i = 0; i < controllers_.size(); ++i)
    if (!to || to(static_cast<int>(i))) controllers_[i].observe(level, positive);
}

void Interleaver::put_back() {
  if (!pending_) throw std::logic_error("interleaver: put_back() without a pending trial");
  round_.push_back(*pending_);
  pending_.reset();
}

}  // namespace ballistic::staircase
