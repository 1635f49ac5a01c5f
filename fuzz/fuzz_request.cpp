// libFuzzer: a study server's request body is a start or an answer, or a BadRequest; what is
// read back writes out and reads again as itself. The first byte picks the parser.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "ballistic/server/wire.h"

using namespace ballistic::server;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string_view body(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    if (data[0] & 1) {
      const StartRequest s = parse_start_request(body);
      if (!(parse_start_request(to_json(s)) == s)) __builtin_trap();
    } else {
      const AnswerRequest a = parse_answer_request(body);
      if (!(parse_answer_request(to_json(a)) == a)) __builtin_trap();
    }
  } catch (const BadRequest&) {
  }
  return 0;
}
