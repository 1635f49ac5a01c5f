#include "ballistic/server/http.h"

#include <pthread.h>
#include <signal.h>
#include <sys/socket.h>

#include <httplib.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "ballistic/server/wire.h"

namespace ballistic::server {
namespace {

// Stops the server at the first SIGINT or SIGTERM, on a thread of its own that takes them (every
// thread started after it blocks them); the destructor lets that thread go and restores the mask,
// so a second signal during a slow shutdown ends the process.
class StopOnSignal {
 public:
  explicit StopOnSignal(httplib::Server& http) {
    sigemptyset(&signals_);
    sigaddset(&signals_, SIGINT);
    sigaddset(&signals_, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &signals_, &previous_);
    thread_ = std::thread([this, &http] {
      int signal = 0;
      sigwait(&signals_, &signal);
      // stop() does nothing before the server runs: a signal just after the start waits for it.
      while (!finished_ && !http.is_running()) std::this_thread::sleep_for(std::chrono::milliseconds(5));
      if (!finished_) http.stop();
    });
  }
  ~StopOnSignal() {
    finished_ = true;
    pthread_kill(thread_.native_handle(), SIGTERM);  // wakes it if it still waits (blocked: never delivered elsewhere)
    thread_.join();
    pthread_sigmask(SIG_SETMASK, &previous_, nullptr);
  }
  StopOnSignal(const StopOnSignal&) = delete;
  StopOnSignal& operator=(const StopOnSignal&) = delete;

 private:
  sigset_t signals_{}, previous_{};
  std::atomic<bool> finished_{false};
  std::thread thread_;
};

}  // namespace

void serve_http(StudyService& service, const ClientFiles& client, const ListenOptions& o, const std::function<void(int)>& on_listening) {
  httplib::Server http;
  const int threads = o.threads;
  http.new_task_queue = [threads] { return new httplib::ThreadPool(static_cast<std::size_t>(threads)); };
  http.set_payload_max_length(kMaxBodyBytes);
  // One request per connection: a kept-alive connection holds a worker thread for seconds after
  // its request, and a few dozen idle browsers would hold them all.
  http.set_keep_alive_max_count(1);
  const auto forward = [&service](const httplib::Request& req, httplib::Response& res) {
    const Response r = service.handle({req.method, req.path, req.body, req.get_header_value("Authorization")});
    res.status = r.status;
    res.set_content(r.body, "application/json");
  };
  // The page and its program, compressed: cpp-httplib compresses text (the page and the script,
  // gzip or brotli as the browser takes) itself on every response, whatever it was given, so
  // only what it leaves (the .wasm) goes out compressed as it was read.
  http.Get("/(s|client)/.*", [&](const httplib::Request& req, httplib::Response& res) {
    const ClientFile* f = client.find(req.path, service.study_name());
    if (!f) {
      res.status = 404;
      res.set_content(client.empty() ? "this server serves no client: start it with --client DIR (scripts/build-web.sh builds one)\n"
                                     : "no such page: the study's page is /s/" + service.study_name() + "?participant=ID\n",
                      "text/plain");
      return;
    }
    res.set_header("Cross-Origin-Opener-Policy", kOpenerPolicy);
    res.set_header("Cross-Origin-Embedder-Policy", kEmbedderPolicy);
    res.set_header("Cache-Control", "no-cache");
    const bool gzip = f->type.rfind("text/", 0) != 0 && req.get_header_value("Accept-Encoding").find("gzip") != std::string::npos;
    if (gzip) res.set_header("Content-Encoding", "gzip");
    res.set_content(gzip ? f->gzipped : f->content, f->type);
  });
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

  // SO_REUSEADDR only (cpp-httplib's default adds SO_REUSEPORT, which would let a second server
  // share the port unnoticed). cpp-httplib listens with a backlog of 5: 200 participants
  // connecting at once overflowed it, and each dropped connection waited a second for TCP to try
  // again; listening again on the bound socket raises it.
  int listening = -1;
  http.set_socket_options([&listening](socket_t sock) {
    const int yes = 1;
    ::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
    listening = sock;
  });
  const int port = o.port == 0 ? http.bind_to_any_port(o.host) : (http.bind_to_port(o.host, o.port) ? o.port : -1);
  if (port <= 0) throw std::runtime_error("cannot listen on " + o.host + ":" + std::to_string(o.port) + " (in use, or not this machine's address)");
  if (listening >= 0) ::listen(listening, SOMAXCONN);
  StopOnSignal stop(http);
  on_listening(port);
  http.listen_after_bind();
}

}  // namespace ballistic::server
