// ballistic: adaptive perception experiments on errors in animated human motion.
#include <cstdio>
#include <exception>
#include <new>

#include <CLI/CLI.hpp>
#include <glog/logging.h>

#include "ballistic/experiment/commands.h"

int main(int argc, char** argv) {
  // Ceres logs through glog: keep its notes off the user's terminal, errors only.
  FLAGS_minloglevel = 2;
  google::InitGoogleLogging(argv[0]);
  CLI::App app{"ballistic: adaptive perception experiments on errors in ballistic human motion"};
  app.require_subcommand(1);
  app.set_version_flag("--version", BALLISTIC_VERSION_STRING);
  ballistic::experiment::add_motion_commands(app);
  ballistic::experiment::add_staircase_commands(app);
  ballistic::experiment::add_analysis_commands(app);
  ballistic::experiment::add_display_commands(app);
  ballistic::experiment::add_study_commands(app);
  ballistic::experiment::add_design_commands(app);
  ballistic::experiment::add_server_commands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const ballistic::experiment::ExitStatus& e) {
    return e.status;
  } catch (const ballistic::experiment::SessionStopped&) {
    return ballistic::experiment::kExitStopped;
  } catch (const std::bad_alloc&) {  // every file read has a limit: this is a bug to report
    std::fprintf(stderr, "ballistic: error: out of memory (every input has a size limit; please report what was run)\n");
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ballistic: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
