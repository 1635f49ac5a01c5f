// libFuzzer: a table of metric constants is MetricThresholds or an std::invalid_argument.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string_view>

#include "ballistic/analysis/metric.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    (void)ballistic::analysis::MetricThresholds::parse_tsv(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.tsv");
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
