// libFuzzer: a session manifest is a Manifest or an std::invalid_argument; a Manifest's study,
// participant and session are checked against a session folder (tiny/sim-001/session-001).
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>

#include "ballistic/logging/log.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const ballistic::logging::Manifest m = ballistic::logging::parse_manifest(std::string_view(reinterpret_cast<const char*>(data), size));
    const std::string problem = ballistic::logging::manifest_folder_problem(m, "out/tiny/sim-001/session-001");
    if (problem.empty() && (m.study != "tiny" || m.participant != "sim-001" || m.session != "session-001")) __builtin_trap();
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
