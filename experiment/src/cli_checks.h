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

}  // namespace ballistic::experiment
