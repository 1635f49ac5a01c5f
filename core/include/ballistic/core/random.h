// Portable random draws and seed derivation: the same seed gives the same numbers on every
// platform and standard library (std::uniform_*_distribution does not promise that).
#pragma once

#include <cstdint>
#include <initializer_list>
#include <random>

namespace ballistic::core {

// The splitmix64 finaliser: a bijection on 64 bits that scatters nearby inputs.
inline std::uint64_t mix_seed(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}
// A seed for one independent stream, from a base seed and the stream's coordinates (participant,
// trial, sample, ...): derive_seed(s, {a, b}) differs from derive_seed(s, {b, a}).
std::uint64_t derive_seed(std::uint64_t seed, std::initializer_list<std::uint64_t> stream);

// A participant's generators in a study seeded `seed`: participant_rng for draw stream `index`
// of participant stream `participant` (the session engine plans trial i from index i, and draws
// the participant's own traits from index -1); answer_rng for the simulated answer to trial
// `index`, a stream apart from planning's, so that any client that knows the seed, the
// participant's stream and the trial's index (a browser's simulated participant) answers alike.
std::mt19937_64 participant_rng(std::uint64_t seed, std::uint64_t participant, int index);
std::mt19937_64 answer_rng(std::uint64_t seed, std::uint64_t participant, int index);

// A uniform integer in [0, n), without modulo bias; throws std::invalid_argument for n = 0.
std::uint64_t uniform_below(std::mt19937_64& rng, std::uint64_t n);
// A uniform double in [0, 1), from the top 53 bits of one draw of a 64-bit generator.
template <class Rng>
double uniform_unit(Rng& rng) {
  static_assert(Rng::min() == 0 && Rng::max() == ~std::uint64_t{0}, "uniform_unit needs a 64-bit generator");
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

// SplitMix64 (Steele, Lea and Flood 2014), a UniformRandomBitGenerator whose state is one word:
// for many short streams (a bootstrap's samples), where seeding a Mersenne Twister (312 words)
// costs more than the draws. next() = mix_seed of a state stepped by the golden gamma.
struct SplitMix64 {
  using result_type = std::uint64_t;
  std::uint64_t state;
  explicit SplitMix64(std::uint64_t seed) : state(seed) {}
  static constexpr result_type min() { return 0; }
  static constexpr result_type max() { return ~result_type{0}; }
  result_type operator()() {
    const std::uint64_t x = state;
    state += 0x9e3779b97f4a7c15ULL;
    return mix_seed(x);
  }
};

}  // namespace ballistic::core
