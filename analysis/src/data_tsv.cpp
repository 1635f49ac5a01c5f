#include "ballistic/analysis/data_tsv.h"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace ballistic::analysis {
namespace {
// The largest level a data file may hold (in its own unit): beyond it a fit's sums overflow.
constexpr double kMaxLevel = 1e6;
}  // namespace

Data parse_data_tsv(std::string_view text, std::string_view source) {
  std::istringstream in{std::string(text)};
  std::string line;
  int line_no = 0;
  std::vector<std::string> header;
  std::vector<double> level, k, n;
  std::vector<int> response;
  const auto fail = [&](const std::string& why) { throw std::invalid_argument(std::string(source) + ":" + std::to_string(line_no) + ": " + why); };
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos || line[line.find_first_not_of(" \t")] == '#') continue;
    std::istringstream cells(line);
    std::vector<std::string> v;
    for (std::string c; cells >> c;) v.push_back(c);
    if (header.empty()) {
      header = v;
      if (header != std::vector<std::string>{"level", "k", "n"} && header != std::vector<std::string>{"level", "response"})
        fail("the header must be 'level k n' or 'level response'");
      continue;
    }
    if (v.size() != header.size()) fail("expected " + std::to_string(header.size()) + " columns, found " + std::to_string(v.size()));
    std::vector<double> x;
    for (std::size_t i = 0; i < v.size(); ++i) {
      std::size_t used = 0;
      double d = 0;
      try { d = std::stod(v[i], &used); } catch (const std::exception&) { used = 0; }
      if (used != v[i].size() || !std::isfinite(d)) fail(header[i] + " '" + v[i] + "' is not a number");
      x.push_back(d);
    }
    if (std::abs(x[0]) > kMaxLevel) fail("level " + v[0] + " must lie in [-1e6, 1e6]");
    level.push_back(x[0]);
    if (header.size() == 3) {
      if (x[1] != std::floor(x[1])) fail("k '" + v[1] + "' must be a whole number of trials");
      if (x[2] != std::floor(x[2])) fail("n '" + v[2] + "' must be a whole number of trials");
      if (x[2] <= 0) fail("n must be positive");
      if (x[2] > 1e7) fail("n must be at most 10000000 trials");
      if (x[1] < 0 || x[1] > x[2]) fail("k must lie between 0 and n");
      k.push_back(x[1]);
      n.push_back(x[2]);
    } else {
      if (x[1] != 0 && x[1] != 1) fail("response must be 0 or 1");
      response.push_back(static_cast<int>(x[1]));
    }
  }
  if (header.empty()) throw std::invalid_argument(std::string(source) + ": empty file, expected a header line");
  if (level.empty()) throw std::invalid_argument(std::string(source) + ": no data rows");
  return header.size() == 3 ? Data::grouped(level, k, n) : Data::trials(level, response);
}

}  // namespace ballistic::analysis
