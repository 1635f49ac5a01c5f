// libFuzzer: the BVH reader never crashes, never reaches undefined behaviour, and allocates no
// more than a small multiple of its input; bad input is a BvhError.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "ballistic/stimulus/bvh.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    (void)ballistic::stimulus::parse_bvh(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.bvh");
  } catch (const ballistic::stimulus::BvhError&) {
  }
  return 0;
}
