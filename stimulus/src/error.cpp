#include "ballistic/stimulus/error.h"

#include <cmath>
#include <stdexcept>

#include "ballistic/core/names.h"

namespace ballistic::stimulus {
namespace {

using core::PaperCondition;

// One row per variety: name, unit, direction words, ground axis, vertical, gravity, paper conditions.
constexpr VarietyTraits kVarieties[] = {
    {ErrorVariety::None, "none", "", {"", ""}, GroundAxis::None, false, false, {}},
    {ErrorVariety::Horizontal, "horizontal", "m/s", {"acceleration", "deceleration"}, GroundAxis::Along, false, false,
     {PaperCondition::HorizontalAcceleration, PaperCondition::HorizontalDeceleration}},
    {ErrorVariety::Vertical, "vertical", "m/s", {"acceleration", "deceleration"}, GroundAxis::None, true, false,
     {PaperCondition::VerticalAcceleration, PaperCondition::VerticalDeceleration}},
    {ErrorVariety::Gravity, "gravity", "m/s^2", {"decreased", "increased"}, GroundAxis::None, false, true,
     {PaperCondition::GravityDecreased, PaperCondition::GravityIncreased}},
    {ErrorVariety::Composite, "composite", "m/s", {"acceleration", "deceleration"}, GroundAxis::Along, true, false, {}},
    {ErrorVariety::Lateral, "lateral", "m/s", {"left", "right"}, GroundAxis::Across, false, false, {}},
};
constexpr std::size_t kVarietyCount = sizeof kVarieties / sizeof kVarieties[0];
constexpr auto kVarietyNames = core::name_table(kVarieties, &VarietyTraits::variety, &VarietyTraits::name);
constexpr core::NameTable<Deseam, 2> kDeseamNames{{{Deseam::Paper, "paper"}, {Deseam::AfterLanding, "after-landing"}}};

void check_range(const char* field, double value, double lo, double hi, const char* unit) {
  if (!std::isfinite(value) || value < lo || value > hi)
    throw std::invalid_argument(std::string(field) + " " + std::to_string(value) + " " + unit + " is outside [" +
                                std::to_string(lo) + ", " + std::to_string(hi) + "] " + unit);
}

}  // namespace

const VarietyTraits& traits(ErrorVariety v) {
  for (const VarietyTraits& t : kVarieties)
    if (t.variety == v) return t;
  throw std::invalid_argument("traits: not an error variety");
}

std::string_view variety_name(ErrorVariety v) { return core::name_of(kVarietyNames, v); }
ErrorVariety parse_variety(std::string_view name) { return core::parse_name(kVarietyNames, name, "error variety"); }

std::string variety_names() {
  std::string out;
  for (std::size_t i = 1; i < kVarietyCount; ++i) out += std::string(i == 1 ? "" : i + 1 == kVarietyCount ? " or " : ", ") + std::string(kVarieties[i].name);
  return out;
}

int parse_direction(ErrorVariety v, std::string_view word) {
  const VarietyTraits& t = traits(v);
  if (word == t.directions[0]) return +1;
  if (word == t.directions[1]) return -1;
  throw std::invalid_argument("direction '" + std::string(word) + "' of a " + std::string(t.name) + " error is not " +
                              std::string(t.directions[0]) + " or " + std::string(t.directions[1]));
}

std::string_view deseam_name(Deseam d) { return core::name_of(kDeseamNames, d); }
Deseam parse_deseam(std::string_view name) { return core::parse_name(kDeseamNames, name, "deseam placement"); }

void validate(const ErrorSpec& s) {
  check_range("horizontal error", s.horizontal, -5.0, 5.0, "m/s");
  check_range("vertical error", s.vertical, -5.0, 5.0, "m/s");
  check_range("gravity", s.gravity, -50.0, -1.0, "m/s^2");
}

double zero_value(ErrorVariety v) { return traits(v).gravity ? core::kGravity : 0.0; }

ErrorSpec make_error(ErrorVariety v, double value, double vertical) {
  const VarietyTraits& t = traits(v);
  ErrorSpec s;
  s.variety = v;
  if (t.gravity) s.gravity = value;
  else if (t.ground != GroundAxis::None) s.horizontal = value;
  else if (t.vertical) s.vertical = value;
  if (t.two_parts()) s.vertical = vertical;
  return s;
}

}  // namespace ballistic::stimulus
