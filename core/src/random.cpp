#include "ballistic/core/random.h"

#include <cstdint>
#include <stdexcept>

namespace ballistic::core {

std::mt19937_64 participant_rng(std::uint64_t seed, std::uint64_t participant, int index) {
  return std::mt19937_64(mix_seed(seed ^ mix_seed(participant * 1000003ULL + 17) ^ mix_seed(static_cast<std::uint64_t>(index) + 0x51ULL)));
}

std::mt19937_64 answer_rng(std::uint64_t seed, std::uint64_t participant, int index) {
  return participant_rng(seed ^ 0x616e7377657273ULL, participant, index);  // "answers"
}

std::uint64_t derive_seed(std::uint64_t seed, std::initializer_list<std::uint64_t> stream) {
  std::uint64_t h = seed;
  for (std::uint64_t coordinate : stream) h = mix_seed(h ^ mix_seed(coordinate));
  return h;
}

std::uint64_t uniform_below(std::mt19937_64& rng, std::uint64_t n) {
  if (n == 0) throw std::invalid_argument("uniform_below: empty range");
  const std::uint64_t limit = UINT64_MAX - UINT64_MAX % n;  // reject the incomplete last block
  std::uint64_t x;
  do x = rng(); while (x >= limit);
  return x % n;
}

}  // namespace ballistic::core
