// Portable random draws and seed derivation: the same seed gives the same numbers on every
// platform and standard library (std::uniform_*_distribution does not promise that).
#pragma once

#include <cstdint>
#include <initializer_list>
#include <random>

namespace ballistic::core {

// The splitmix64 finaliser: a bijection on 64 bits that scatters nearby inputs.
std::uint64_t mix_seed(std::uint64_t x);
// A seed for one independent stream, from a base seed and the stream's coordinates (participant,
// trial, sample, ...): derive_seed(s, {a, b}) differs from derive_seed(s, {b, a}).
std::uint64_t derive_seed(std::uint64_t seed, std::initializer_list<std::uint64_t> stream);

// A uniform integer in [0, n), without modulo bias; throws std::invalid_argument for n = 0.
std::uint64_t uniform_below(std::mt19937_64& rng, std::uint64_t n);
// A uniform double in [0, 1), from the top 53 bits of one draw.
double uniform_unit(std::mt19937_64& rng);

}  // namespace ballistic::core
