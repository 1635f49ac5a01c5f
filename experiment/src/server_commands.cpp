// serve, participate and export: their work is in libballistic_server.so (server/), loaded when
// one of them runs; the library reads the command's own options (--help included).
#include <string>
#include <vector>

#include "ballistic/experiment/commands.h"
#include "plugin.h"

namespace ballistic::experiment {

void add_server_commands(CLI::App& app) {
  const std::pair<const char*, const char*> commands[] = {
      {"serve", "Run a study for participants over HTTP, every answer in a database (SQLite or PostgreSQL)"},
      {"participate", "Simulated participants of a study server, over HTTP"},
      {"export", "Write a study server's sessions as the lab's folders"},
  };
  for (const auto& [name, what] : commands) {
    CLI::App* cmd = app.add_subcommand(name, what);
    cmd->prefix_command();
    cmd->set_help_flag();
    cmd->callback([cmd, command = std::string(name)] {
      using Main = int (*)(int, char**);
      const auto server_main = reinterpret_cast<Main>(plugin_entry("libballistic_server.so", "ballistic_server_main", command.c_str()));
      std::vector<std::string> args{"ballistic", command};
      for (const std::string& a : cmd->remaining()) args.push_back(a);
      std::vector<char*> argv;
      for (std::string& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      if (const int status = server_main(static_cast<int>(args.size()), argv.data()); status != 0) throw ExitStatus{status};
    });
  }
}

}  // namespace ballistic::experiment
