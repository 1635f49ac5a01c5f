#include "ballistic/server/http.h"

#include <pthread.h>
#include <signal.h>
#include <sys/socket.h>

#include <httplib.h>

#include <thread>

#include "ballistic/server/wire.h"

namespace ballistic::server {

void serve_http(StudyService& service, const ListenOptions& o, const std::function<void(int)>& on_listening) {
  // The signals are taken by one thread that stops the server; every other thread blocks them.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);

  httplib::Server http;
  const int threads = o.threads;
  http.new_task_queue = [threads] { return new httplib::ThreadPool(static_cast<std::size_t>(threads)); };
  http.set_payload_max_length(kMaxBodyBytes);
  http.set_keep_alive_max_count(100);
  const auto forward = [&service](const httplib::Request& req, httplib::Response& res) {
    const Response r = service.handle({req.method, req.path, req.body, req.get_header_value("Authorization")});
    res.status = r.status;
    res.set_content(r.body, "application/json");
  };
  http.Get(".*", forward);
  http.Post(".*", forward);
  http.Put(".*", forward);
  http.Delete(".*", forward);
  http.Patch(".*", forward);
  http.set_error_handler([](const httplib::Request&, httplib::Response& res) {
    if (!res.body.empty()) return;
    const std::string why = res.status == 413 ? "the body is larger than " + std::to_string(kMaxBodyBytes) + " bytes"
                                              : "the request was refused (HTTP " + std::to_string(res.status) + ")";
    res.set_content("{\"error\":\"" + why + "\"}", "application/json");
  });

  // cpp-httplib listens with a backlog of 5: 200 participants connecting at once overflowed it,
  // and each dropped connection waited a second for TCP to try again. Listening again on the
  // bound socket raises it.
  int listening = -1;
  http.set_socket_options([&listening](socket_t sock) {
    httplib::default_socket_options(sock);
    listening = sock;
  });
  const int port = o.port == 0 ? http.bind_to_any_port(o.host) : (http.bind_to_port(o.host, o.port) ? o.port : -1);
  if (port <= 0) throw std::runtime_error("cannot listen on " + o.host + ":" + std::to_string(o.port) + " (in use, or not this machine's address)");
  if (listening >= 0) ::listen(listening, SOMAXCONN);
  std::thread stopper([&http, stop_signals] {
    int signal = 0;
    sigwait(&stop_signals, &signal);
    http.stop();
  });
  on_listening(port);
  http.listen_after_bind();
  if (stopper.joinable()) {
    pthread_kill(stopper.native_handle(), SIGTERM);  // listen ended by itself: let the stopper go
    stopper.join();
  }
}

}  // namespace ballistic::server
