// Small helpers the experiment module's reports and checks share (private to the module).
#pragma once

#include <array>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ballistic/core/psychometric.h"

namespace ballistic::experiment {

// printf-style formatting into a string (at most 255 characters).
inline std::string format(const char* fmt, auto... args) {
  char buf[256];
  std::snprintf(buf, sizeof buf, fmt, args...);
  return buf;
}

// A number for JSON, or null when it is not finite (JSON has no NaN).
inline nlohmann::json number_or_null(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }
// An interval [low, high] as a JSON pair, each end null where it is not finite.
inline nlohmann::json interval_or_null(const std::array<double, 2>& x) { return {number_or_null(x[0]), number_or_null(x[1])}; }

// The strings joined by `separator`.
inline std::string join(const std::vector<std::string>& parts, const char* separator = ", ") {
  std::string out;
  for (const std::string& p : parts) out += (out.empty() ? "" : separator) + p;
  return out;
}

// A threshold target for people: "P(correct) = 0.794" or "d' = 0.25".
inline std::string target_text(bool probability, double value) {
  return probability ? format("P(correct) = %.3g", value) : format("d' = %.3g", value);
}

// A fitted model's family name, or `none` when no model was fitted.
inline std::string model_name(const std::optional<core::Family>& family, const char* none = "-") {
  return family ? std::string(core::family_name(*family)) : std::string(none);
}

}  // namespace ballistic::experiment
