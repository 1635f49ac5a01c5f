// Numbers to and from text, the same on every platform the project builds for: std::from_chars
// and std::to_chars where the standard library has them for double (libstdc++ 11 and later), a
// C-locale strtod and a shortest-%.17g search where it does not (emscripten 3.1.6's libc++).
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace ballistic::core {

// The whole of `text` read as a double ("0.35", "-1e-3", "inf"; no leading '+' or space), or
// nothing when any of it is not part of the number.
std::optional<double> parse_double(std::string_view text);

// The shortest text that reads back as exactly `v` ("0.35", not "0.34999999999999998"); finite
// values only. The fallback writes the same digits but may choose the other notation for large
// integers ("2.2519112392970973e+17" where to_chars writes "225191123929709728").
std::string shortest_text(double v);

}  // namespace ballistic::core
