// libFuzzer: the study-config reader (with toml++ compiled into this harness, instrumented)
// refuses bad input with a ConfigError and nothing else.
#include <cstddef>
#include <cstdint>
#include <string>

#include "ballistic/experiment/config.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    (void)ballistic::experiment::parse_config(std::string(reinterpret_cast<const char*>(data), size), "fuzz.toml");
  } catch (const ballistic::experiment::ConfigError&) {
  }
  return 0;
}
