// The service behind HTTP (cpp-httplib): every request goes to StudyService::handle, bodies over
// kMaxBodyBytes are refused with 413 before they are read whole, one request per connection.
#pragma once

#include <functional>
#include <string>

#include "ballistic/server/client_files.h"
#include "ballistic/server/service.h"

namespace ballistic::server {

struct ListenOptions {
  std::string host = "127.0.0.1";
  int port = 8080;    // 0: any free port
  int threads = 64;   // requests served at once
};

// Serves the service, and the participant's page and program from `client` (none: the API
// only), until SIGINT or SIGTERM (then stops taking requests and returns). `on_listening` gets
// the port once it is bound. Throws std::runtime_error when the address cannot be bound (also
// when another server listens there).
void serve_http(StudyService& service, const ClientFiles& client, const ListenOptions& options,
                const std::function<void(int port)>& on_listening);

}  // namespace ballistic::server
