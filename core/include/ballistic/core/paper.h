// Reitsma & Pollard (2003): the six conditions of its Table 1 and their regression lines.
#pragma once

#include <string_view>

namespace ballistic::core {

enum class PaperCondition { HorizontalAcceleration, HorizontalDeceleration, VerticalAcceleration,
                            VerticalDeceleration, GravityDecreased, GravityIncreased };
std::string_view condition_name(PaperCondition c);   // "H_accel", ... as in table1_sensitivity.tsv
PaperCondition parse_condition(std::string_view s);  // throws std::invalid_argument

// d' = intercept + slope |E|, |E| in m/s (velocity errors) or m/s^2 (gravity errors).
struct RegressionLine {
  double intercept, slope;
};
// Table 1's last column.
RegressionLine table1_line(PaperCondition c);

}  // namespace ballistic::core
