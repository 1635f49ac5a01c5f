#include "ballistic/core/paper.h"

#include "ballistic/core/names.h"

namespace ballistic::core {
namespace {

constexpr NameTable<PaperCondition, 6> kConditionNames{{{PaperCondition::HorizontalAcceleration, "H_accel"},
                                                        {PaperCondition::HorizontalDeceleration, "H_decel"},
                                                        {PaperCondition::VerticalAcceleration, "V_accel"},
                                                        {PaperCondition::VerticalDeceleration, "V_decel"},
                                                        {PaperCondition::GravityDecreased, "G_decr"},
                                                        {PaperCondition::GravityIncreased, "G_incr"}}};

}  // namespace

std::string_view condition_name(PaperCondition c) { return name_of(kConditionNames, c); }
PaperCondition parse_condition(std::string_view s) { return parse_name(kConditionNames, s, "condition"); }

RegressionLine table1_line(PaperCondition c) {
  // Reitsma & Pollard (2003), Table 1, last column, in the order of the enum.
  static const RegressionLine lines[] = {{0.00, 2.44}, {0.05, 1.52}, {-0.25, 2.32}, {0.00, 0.81}, {-0.12, 0.48}, {-0.05, 0.10}};
  return lines[static_cast<int>(c)];
}

}  // namespace ballistic::core
