// Numbers to and from text (core/numbers.h): the standard library's from_chars and to_chars,
// and, built with BALLISTIC_NUMBERS_FALLBACK, the strtod fallback the web build uses. Both
// builds of this file must agree with the standard library's own answers.
#include <charconv>
#include <cstring>
#include <cmath>
#include <limits>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "ballistic/core/numbers.h"

namespace {

using ballistic::core::parse_double;
using ballistic::core::shortest_text;

// The reference: libstdc++'s own from_chars and to_chars for double.
std::optional<double> reference_parse(const std::string& t) {
  double v = 0;
  const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  if (ec != std::errc() || end != t.data() + t.size()) return std::nullopt;
  return v;
}
std::string reference_text(double v) {
  char buf[32];
  return std::string(buf, std::to_chars(buf, buf + sizeof buf, v).ptr);
}

TEST(Numbers, TextAcceptedAndRefusedAsFromCharsDoes) {
  for (const std::string t : {"0", "0.35", "-1e-3", "1E+5", "12345678901234567890", ".5", "5.", "inf", "-inf", "1e400", "4.9e-324",
                              "", "+1", " 1", "1 ", "0x10", "1e", "e5", "--1", "1,5", "nan(", "abc", "0.3.4"}) {
    const auto mine = parse_double(t), theirs = reference_parse(t);
    ASSERT_EQ(mine.has_value(), theirs.has_value()) << "'" << t << "'";
    if (mine && !std::isnan(*mine)) {
      EXPECT_EQ(*mine, *theirs) << "'" << t << "'";
    }
  }
}

// The digits of a number's text from its first non-zero one to its last non-zero one ("-0.0350"
// and "3.5e-2": 2; "225191123929709728": 18).
int significant_digits(const std::string& text) {
  const std::string mantissa = text.substr(0, text.find_first_of("eE"));
  std::string digits;
  for (char c : mantissa)
    if (c >= '0' && c <= '9') digits += c;
  const auto first = digits.find_first_not_of('0'), last = digits.find_last_not_of('0');
  return first == std::string::npos ? 0 : static_cast<int>(last - first + 1);
}

TEST(Numbers, EveryDoubleWritesShortestAndReadsBack) {
  std::mt19937_64 rng(20261222);
  std::uniform_int_distribution<std::uint64_t> bits;
  int checked = 0;
  for (int i = 0; i < 20000; ++i) {
    double v;
    const std::uint64_t b = bits(rng);
    std::memcpy(&v, &b, sizeof v);
    if (!std::isfinite(v)) continue;
    const std::string text = shortest_text(v);
    ASSERT_EQ(parse_double(text), v) << text;
    EXPECT_LE(significant_digits(text), significant_digits(reference_text(v))) << text << " against " << reference_text(v);
    ++checked;
  }
  EXPECT_GT(checked, 19000);
  for (double v : {0.35, -9.8, 0.1 + 0.2, 1e-300, 123456789.0, 0.0})
    EXPECT_EQ(parse_double(shortest_text(v)), v) << shortest_text(v);
  EXPECT_EQ(shortest_text(0.35), "0.35");
  EXPECT_EQ(shortest_text(-9.8), "-9.8");
}

}  // namespace
