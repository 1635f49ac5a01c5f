// Inputs that fuzzing and hand tests found to drive a reader into undefined behaviour or huge
// allocations (tests/data/regressions/): each is refused with a message, and the readers
// allocate no more than a small multiple of their input.
#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <new>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "ballistic/analysis/data_tsv.h"
#include "ballistic/experiment/config.h"
#include "ballistic/logging/log.h"
#include "ballistic/stimulus/bvh.h"
#include "support.h"

namespace {

// Bytes allocated through operator new now, and at most since reset_peak().
std::atomic<std::size_t> g_live{0}, g_peak{0};

void* counted_new(std::size_t n) {
  void* p = std::malloc(n + 16);
  if (!p) throw std::bad_alloc();
  *static_cast<std::size_t*>(p) = n;
  const std::size_t live = g_live += n;
  for (std::size_t peak = g_peak.load(); live > peak && !g_peak.compare_exchange_weak(peak, live);) {
  }
  return static_cast<char*>(p) + 16;
}

void counted_delete(void* p) noexcept {
  if (!p) return;
  void* base = static_cast<char*>(p) - 16;
  g_live -= *static_cast<std::size_t*>(base);
  std::free(base);
}

// The peak allocation (bytes above what was live before) while f runs.
template <class F>
std::size_t peak_allocation(F&& f) {
  const std::size_t base = g_live.load();
  g_peak = base;
  f();
  return g_peak.load() - base;
}

using ballistic::testing::read_file;

const std::filesystem::path kRegressions = ballistic::testing::test_data_dir() / "regressions";

template <class E, class F>
std::string message_of(F&& f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  }
  return "(no exception)";
}

}  // namespace

void* operator new(std::size_t n) { return counted_new(n); }
void* operator new[](std::size_t n) { return counted_new(n); }
void operator delete(void* p) noexcept { counted_delete(p); }
void operator delete[](void* p) noexcept { counted_delete(p); }
void operator delete(void* p, std::size_t) noexcept { counted_delete(p); }
void operator delete[](void* p, std::size_t) noexcept { counted_delete(p); }

TEST(Readers, ABvhClaimingAHundredMillionFramesAllocatesLittle) {
  const auto path = kRegressions / "bvh" / "claims_100M_frames.bvh";
  const std::string text = read_file(path);
  ASSERT_LT(text.size(), 400u);
  std::string what;
  const std::size_t peak = peak_allocation([&] {
    what = message_of<ballistic::stimulus::BvhError>([&] { ballistic::stimulus::parse_bvh(text, path.string()); });
  });
  // Refused at its Frames line now: 100 M frames of 1/120 s would last 9.6 days.
  EXPECT_NE(what.find(":17: 100000000 frames of 0.008333 s: more than the 600 s a motion may last"), std::string::npos) << what;
  EXPECT_LT(peak, 50u << 20) << "the reader allocated " << peak << " bytes for " << text.size();
  EXPECT_LT(peak, 64 * text.size() + (64u << 10));  // a small multiple of the input
}

TEST(Readers, ConfigsThatReachTomlsUndefinedBehaviourAreRefused) {
  struct Case { const char* file; int line; const char* character; };
  for (const auto& [file, line, character] : {Case{"u02a2_reaches_unreachable.toml", 1, "U+02A2"},
                                              Case{"u02a2_in_multiline_string.toml", 4, "U+02A2"},
                                              Case{"ufeea_reaches_unreachable.toml", 1, "U+FEEA"},
                                              Case{"u02a4_after_a_backslash.toml", 1, "U+02A4"},
                                              Case{"u2d82_reaches_unreachable.toml", 1, "U+2D82"}}) {
    const auto path = kRegressions / "config" / file;
    const std::string what = message_of<ballistic::experiment::ConfigError>(
        [&] { ballistic::experiment::parse_config(read_file(path), path); });
    EXPECT_NE(what.find(path.string() + ":" + std::to_string(line) + ": the character " + character), std::string::npos) << what;
  }
}

TEST(Readers, OutOfRangeNumbersNeverBecomeIntegers) {
  const std::string line = read_file(kRegressions / "log_line" / "index_1e300.json");
  EXPECT_EQ(message_of<std::invalid_argument>([&] { ballistic::logging::from_json_line(line); }),
            "field 'index' has the wrong type or range");
  std::uint32_t crc = 0;
  EXPECT_NE(message_of<std::invalid_argument>([&] { ballistic::logging::unseal_line(line, 0, crc); }), "(no exception)");
  EXPECT_EQ(message_of<std::invalid_argument>(
                [] { ballistic::logging::parse_manifest(read_file(kRegressions / "manifest" / "trials_1e300.json")); }),
            "field 'trials' has the wrong type or range");
  EXPECT_EQ(message_of<std::invalid_argument>(
                [] { ballistic::logging::parse_manifest(read_file(kRegressions / "manifest" / "seed_negative_fraction.json")); }),
            "field 'seed' has the wrong type or range");
  EXPECT_EQ(message_of<std::invalid_argument>([] { ballistic::analysis::parse_data_tsv("level k n\n0.1 1 1e12\n", "d.tsv"); }),
            "d.tsv:2: n must be at most 10000000 trials");
}
