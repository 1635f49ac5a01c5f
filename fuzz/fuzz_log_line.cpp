// libFuzzer: a trial-log line (sealed or not) is a record or an std::invalid_argument.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string_view>

#include "ballistic/logging/log.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view line(reinterpret_cast<const char*>(data), size);
  try {
    (void)ballistic::logging::from_json_line(line);
  } catch (const std::invalid_argument&) {
  }
  try {
    std::uint32_t crc = 0;
    (void)ballistic::logging::unseal_line(line, 0, crc);
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
