// Response data as text: the table `ballistic fit` reads.
//
//   # comment lines and blank lines are skipped
//   level   k   n          grouped counts: k positive of n at each level
//   level   response       or one trial a row, response 0 or 1
//
// Values are separated by tabs or spaces; a CR before the newline is allowed. k and n are whole
// numbers (n up to 1e7), levels lie in [-1e6, 1e6].
#pragma once

#include <string_view>

#include "ballistic/analysis/fit.h"

namespace ballistic::analysis {

// Parses the table; throws std::invalid_argument "SOURCE:LINE: what is wrong" (`source` names
// the text in messages, a file name say).
Data parse_data_tsv(std::string_view text, std::string_view source);

}  // namespace ballistic::analysis
