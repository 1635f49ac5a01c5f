// Shared helpers for the test suites: where the reference data lives, and the clips to test on.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace ballistic::testing {

inline std::filesystem::path shared_dir() { return BALLISTIC_SHARED_DIR; }
inline std::filesystem::path test_data_dir() { return BALLISTIC_TEST_DATA; }
inline std::filesystem::path mocap_dir() { return shared_dir() / "data" / "mocap"; }

// CI always has ../shared; elsewhere a missing copy skips the tests that need it.
inline bool have_shared() {
  if (std::filesystem::exists(mocap_dir() / "MANIFEST.tsv")) return true;
  return false;
}
#define BALLISTIC_REQUIRE_SHARED()                                                           \
  do {                                                                                       \
    if (!::ballistic::testing::have_shared()) {                                              \
      if (std::getenv("CI")) FAIL() << "CI needs the shared data at " << BALLISTIC_SHARED_DIR; \
      GTEST_SKIP() << "no shared data at " << BALLISTIC_SHARED_DIR;                          \
    }                                                                                        \
  } while (0)

// Statistical tests with hundreds of thousands of fits run in the normal build only: the
// sanitizer build exists to find memory and undefined-behaviour errors, and the same code paths
// run there in the smaller tests.
#ifdef BALLISTIC_SANITIZED
#define BALLISTIC_HEAVY_TEST() GTEST_SKIP() << "statistical test: runs in the normal build"
#else
#define BALLISTIC_HEAVY_TEST() (void)0
#endif

// The rows of a TSV file with a header (lines starting with '#' skipped), as name -> value maps.
inline std::vector<std::map<std::string, std::string>> read_tsv(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::vector<std::map<std::string, std::string>> rows;
  std::vector<std::string> header;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, '\t')) cells.push_back(cell);
    if (header.empty()) { header = cells; continue; }
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < header.size() && i < cells.size(); ++i) row[header[i]] = cells[i];
    rows.push_back(row);
  }
  return rows;
}

inline std::vector<std::filesystem::path> cmu_clips() {
  std::vector<std::filesystem::path> clips;
  if (!have_shared()) return clips;
  for (const auto& row : read_tsv(mocap_dir() / "MANIFEST.tsv")) clips.push_back(mocap_dir() / row.at("file"));
  return clips;
}

// A file's whole contents ("" when it cannot be read).
inline std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

}  // namespace ballistic::testing
