// libballistic_server.so: serve, participate and export, loaded by the program when one of them
// is run (cpp-httplib, OpenSSL, SQLite and libpq stay out of every other command's start).
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "ballistic/experiment/config.h"
#include "ballistic/experiment/session.h"
#include "ballistic/server/client_files.h"
#include "ballistic/server/export.h"
#include "ballistic/server/http.h"
#include "ballistic/server/participate.h"
#include "ballistic/server/service.h"

namespace ballistic::server {
namespace {

// "HOST:PORT" into options; throws CLI::ValidationError.
ListenOptions listen_address(const std::string& text) {
  const auto colon = text.rfind(':');
  ListenOptions o;
  try {
    if (colon == std::string::npos || colon == 0) throw std::invalid_argument("");
    o.host = text.substr(0, colon);
    std::size_t used = 0;
    o.port = std::stoi(text.substr(colon + 1), &used);
    if (used != text.size() - colon - 1 || o.port < 0 || o.port > 65535) throw std::invalid_argument("");
  } catch (const std::exception&) {
    throw CLI::ValidationError("--listen", "'" + text + "' is not HOST:PORT (port 0-65535)");
  }
  return o;
}

// The default database: a SQLite file beside the study config, named after it.
std::string default_database(const std::string& config) {
  std::filesystem::path p(config);
  p.replace_extension(".sqlite");
  return p.string();
}

void add_serve(CLI::App& app) {
  auto* cmd = app.add_subcommand("serve", "Run a study for participants over HTTP, every answer in a database");
  struct Args { std::string config, listen = "127.0.0.1:8080", db, client; int threads = 64; };
  auto a = std::make_shared<Args>();
  cmd->add_option("CONFIG", a->config, "Study config (TOML)")->required();
  cmd->add_option("--listen", a->listen, "HOST:PORT to listen on (port 0: any free one)")->capture_default_str();
  cmd->add_option("--db", a->db, "SQLite file, or postgresql://... (default: the config's name with .sqlite, beside it)");
  cmd->add_option("--threads", a->threads, "Requests served at once")->capture_default_str()->check(CLI::Range(1, 1024));
  cmd->add_option("--client", a->client, "Folder of the participant's page (scripts/build-web.sh builds build-web/client): served at /s/STUDY");
  cmd->callback([a] {
    ListenOptions listen = listen_address(a->listen);
    listen.threads = a->threads;
    experiment::StudyConfig c;
    try {
      c = experiment::load_config(a->config);
    } catch (const experiment::ConfigError& e) {
      throw std::runtime_error(e.what());
    }
    if (!a->client.empty() && !c.motion_files.empty())
      throw std::runtime_error("--client: the participant's page makes the built-in jumps only, and " + c.name + " shows [motions] files");
    const experiment::Sources sources = experiment::load_sources(c);
    const std::string db = a->db.empty() ? default_database(a->config) : a->db;
    StudyStore store(db, std::min(a->threads, 16));
    ServiceOptions options;
    if (const char* token = std::getenv("BALLISTIC_ADMIN_TOKEN")) options.admin_token = token;
    StudyService service(c, sources, store, options);
    const ClientFiles client = a->client.empty() ? ClientFiles() : ClientFiles(a->client);
    serve_http(service, client, listen, [&](int port) {
      std::printf("serving %s at http://%s:%d/api/v1/ (database %s%s)\n", c.name.c_str(), listen.host.c_str(), port,
                  is_postgres_url(db) ? "PostgreSQL" : db.c_str(), options.admin_token.empty() ? "; admin endpoints off" : "");
      if (!client.empty())
        std::printf("participants' link: http://%s:%d/s/%s?participant=ID (%.1f kB to download)\n", listen.host.c_str(), port, c.name.c_str(),
                    client.download_bytes() / 1e3);
      std::fflush(stdout);
    });
    std::printf("stopped\n");
  });
}

void add_participate(CLI::App& app) {
  auto* cmd = app.add_subcommand("participate", "Simulated participants of a study server, over HTTP");
  struct Args { std::vector<std::string> urls; std::string participant; int participants = 0, index = 0; double patience = 120, pace = 0; };
  auto a = std::make_shared<Args>();
  cmd->add_option("URL", a->urls, "Study server(s), e.g. http://127.0.0.1:8080; each request goes to one at random")->required();
  auto* one = cmd->add_option("--participant", a->participant, "One participant id");
  cmd->add_option("--index", a->index, "Its simulated participant: simulate's sim-NNN is NNN-1")->capture_default_str()->needs(one);
  cmd->add_option("--participants", a->participants, "N participants sim-001 ... as simulate names them (a thread each)")->check(CLI::Range(1, 1000))->excludes(one);
  cmd->add_option("--patience", a->patience, "s to wait for any server before giving up")->capture_default_str()->check(CLI::Range(1.0, 86400.0));
  cmd->add_option("--pace", a->pace, "s from one trial's start to the next (0: at once)")->capture_default_str()->check(CLI::Range(0.0, 60.0));
  cmd->callback([a] {
    ParticipateOptions o;
    o.urls = a->urls;
    o.patience = a->patience;
    o.pace = a->pace;
    if (!a->participant.empty()) {
      o.participants = {a->participant};
      o.indices = {a->index};
    } else {
      if (a->participants == 0) throw CLI::ValidationError("participate", "give --participant ID or --participants N");
      for (int p = 0; p < a->participants; ++p) {
        char id[32];
        std::snprintf(id, sizeof id, "sim-%03d", p + 1);
        o.participants.push_back(id);
        o.indices.push_back(p);
      }
    }
    const ParticipateResult r = participate(o);
    for (const std::string& f : r.failures) std::fprintf(stderr, "ballistic: error: %s\n", f.c_str());
    std::printf("%d of %zu participants complete, %ld answers, %ld requests sent again\n", r.complete, o.participants.size(), r.answers,
                r.retries);
    if (!r.answer_seconds.empty()) {
      std::vector<double> t = r.answer_seconds;
      std::sort(t.begin(), t.end());
      const auto at = [&](double q) { return 1e3 * t[std::min(t.size() - 1, static_cast<std::size_t>(q * static_cast<double>(t.size())))]; };
      std::printf("answer + next trial: median %.2f ms, 99th percentile %.2f ms; %.0f answers/s over %.1f s\n", at(0.5), at(0.99),
                  static_cast<double>(t.size()) / r.seconds, r.seconds);
    }
    if (!r.failures.empty()) throw std::runtime_error(std::to_string(r.failures.size()) + " participants did not finish");
  });
}

void add_export(CLI::App& app) {
  auto* cmd = app.add_subcommand("export", "Write a study server's sessions as the lab's folders (verify and report read them)");
  struct Args { std::string db, out, study; };
  auto a = std::make_shared<Args>();
  cmd->add_option("--db", a->db, "SQLite file, or postgresql://...")->required();
  cmd->add_option("--out", a->out, "Output folder")->required();
  cmd->add_option("--study", a->study, "Only this study's sessions");
  cmd->callback([a] {
    if (!is_postgres_url(a->db) && !std::filesystem::exists(sqlite_path(a->db)))  // opening it would make an empty one
      throw std::runtime_error(a->db + ": no such database");
    StudyStore store(a->db, 1, StudyStore::Schema::MustExist);
    const ExportSummary s = export_sessions(store, a->out, a->study);
    std::printf("exported %d sessions (%d complete, %lld trials) into %s\n", s.sessions, s.complete, s.trials, a->out.c_str());
  });
}

}  // namespace
}  // namespace ballistic::server

// The program's command line from the command on: argv[0] "ballistic", argv[1] the command
// (serve, participate or export), then its own arguments. Returns the exit status.
extern "C" __attribute__((visibility("default"))) int ballistic_server_main(int argc, char** argv) {
  CLI::App app{"ballistic: the study server"};
  app.require_subcommand(1);
  ballistic::server::add_serve(app);
  ballistic::server::add_participate(app);
  ballistic::server::add_export(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ballistic: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
