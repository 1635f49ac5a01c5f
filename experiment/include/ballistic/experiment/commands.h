// The `ballistic` program's subcommands. Each registers itself on a CLI11 app; its callback
// does the work and throws CommandError (or a library exception) for bad input, which main()
// prints as one line on stderr before exiting with status 1.
//
// Exit status: 0 done (a session complete); 1 an error, said on stderr; 3 `run` stopped by the
// participant (Q, or the window closed), everything answered kept: --resume goes on; CLI11's
// own codes (105-109) for a command line it cannot parse.
#pragma once

#include <stdexcept>

#include <CLI/CLI.hpp>

namespace ballistic::experiment {

class CommandError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// `run` ended because the participant stopped it: main() exits with kExitStopped.
class SessionStopped : public std::exception {
 public:
  const char* what() const noexcept override { return "stopped by the participant"; }
};
inline constexpr int kExitStopped = 3;

// A command whose own part (a loaded library) already said what went wrong: main() exits with
// `status` and prints nothing more.
struct ExitStatus {
  int status;
};

// synth, inspect, perturb, sphere: motion files in and out.
void add_motion_commands(CLI::App& app);
// staircase-sim: Monte Carlo staircases against a simulated observer.
void add_staircase_commands(CLI::App& app);
// fit and metric: psychometric fits and the ballistic error metric.
void add_analysis_commands(CLI::App& app);
// render and play: motions on screen or in PNGs.
void add_display_commands(CLI::App& app);
// simulate, run and report: whole studies.
void add_study_commands(CLI::App& app);
// check-design: simulated studies against the config's tolerances.
void add_design_commands(CLI::App& app);
// serve, participate, export: the study server (libballistic_server.so, loaded when they run).
void add_server_commands(CLI::App& app);

}  // namespace ballistic::experiment
