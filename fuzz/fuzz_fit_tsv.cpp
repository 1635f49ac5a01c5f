// libFuzzer: the fit command's response table is Data or an std::invalid_argument.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string_view>

#include "ballistic/analysis/data_tsv.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    (void)ballistic::analysis::parse_data_tsv(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.tsv");
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
