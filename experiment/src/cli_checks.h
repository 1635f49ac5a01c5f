// Checks of the program's command-line values (private to the module).
#pragma once

#include <stdexcept>
#include <string>

#include <CLI/CLI.hpp>

namespace ballistic::experiment {

// A CLI11 check that passes what `parse` accepts and says what it says otherwise.
template <class Parse>
CLI::Validator parses_as(Parse parse) {
  return CLI::Validator(
      [parse](std::string& s) {
        try {
          parse(s);
          return std::string();
        } catch (const std::invalid_argument& e) {
          return std::string(e.what());
        }
      },
      "");
}

// A CLI11 check that refuses an empty value (`--out ""` is no folder: never the current one).
inline CLI::Validator non_empty() {
  return CLI::Validator([](std::string& s) { return s.empty() ? std::string("must not be empty") : std::string(); }, "");
}

// The seeds a config or the command line may give: whole numbers in [0, 9e15], as [study] seed.
inline CLI::Validator seed_range() { return CLI::Range(0LL, 9000000000000000LL); }

}  // namespace ballistic::experiment
