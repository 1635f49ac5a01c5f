#include "ballistic/core/numbers.h"

#include <charconv>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace ballistic::core {

// BALLISTIC_NUMBERS_FALLBACK: the fallback on a library that has both (its test builds it so).
#if defined(__cpp_lib_to_chars) && __cpp_lib_to_chars >= 201611L && !defined(BALLISTIC_NUMBERS_FALLBACK)

std::optional<double> parse_double(std::string_view text) {
  double v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return v;
}

std::string shortest_text(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

#else

std::optional<double> parse_double(std::string_view text) {
  // As from_chars: no sign '+', no leading space, no hexadecimal (strtod would take all three).
  if (text.empty() || text.front() == '+' || std::isspace(static_cast<unsigned char>(text.front())) ||
      text.find_first_of("xX") != std::string_view::npos || text.size() > 400)
    return std::nullopt;
  const std::string copy(text);  // strtod needs the terminating NUL
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(copy.c_str(), &end);  // the "C" locale: the only one the web build has
  if (end != copy.c_str() + copy.size()) return std::nullopt;
  // Out of range (from_chars refuses it; strtod gives inf or 0). A subnormal result is fine.
  if (errno == ERANGE && (std::isinf(v) || v == 0)) return std::nullopt;
  return v;
}

std::string shortest_text(double v) {
  char buf[40];
  for (int digits = 1; digits <= 17; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

#endif

}  // namespace ballistic::core
