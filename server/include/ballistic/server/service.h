// The study server's API (v1) as a function from request to response, with no sockets in it:
// `serve` puts it behind HTTP, the tests and the fuzz harness call it directly. It drives the
// session engine (experiment/engine.h) for every participant, and a trial is stored in the
// database before its answer is acknowledged or the next trial handed out.
//
//   GET  /api/v1/study                     the study: name, task, answer scheme, config text
//   POST /api/v1/sessions                  {"participant", "secret"?, "display"?}: starts (201) or resumes (200)
//   GET  /api/v1/sessions/ID               the session's state: its records and next trial (after a reload)
//   PUT  /api/v1/sessions/ID/trials/I      the answer to trial I (wire.h); the same again is a no-op
//   GET  /api/v1/admin/status              sessions and trials stored (admin token)
//   GET  /api/v1/admin/export              every session's manifest and log lines (admin token)
//
// A session's requests carry "Authorization: Bearer SECRET", the secret its start gave; the
// admin endpoints the admin token. Every refusal is a 4xx with {"error": "..."} and changes nothing.
// A secret the server makes is given once, in the start's reply: a client that may lose that
// reply (any client over a network) sends a secret of its own in the start, and can repeat it.
#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "ballistic/experiment/config.h"
#include "ballistic/experiment/engine.h"
#include "ballistic/server/store.h"
#include "ballistic/server/wire.h"

namespace ballistic::server {

struct Request {
  std::string method;         // "GET", "POST", "PUT", ...
  std::string path;           // "/api/v1/sessions/p01/trials/3", no query
  std::string body;
  std::string authorization;  // the Authorization header, as sent
};

struct Response {
  int status = 200;
  std::string body;  // JSON
};

struct ServiceOptions {
  std::string admin_token;  // empty: the admin endpoints refuse every request (403)
  std::string mode = "online";  // the manifests' mode
};

class StudyService {
 public:
  // `config`, `sources` and `store` must outlive the service.
  StudyService(const experiment::StudyConfig& config, const experiment::Sources& sources, StudyStore& store, ServiceOptions options = {});
  ~StudyService();
  // Safe from many threads at once. Never throws: the client's mistakes are 4xx, the database's
  // failures 503 (nothing acknowledged: a retry is safe).
  Response handle(const Request& request) noexcept;
  // The study's name: its page is /s/NAME.
  const std::string& study_name() const { return config_.name; }

 private:
  struct Live;
  Response route(const Request& request);
  Response study() const;
  Response start(const Request& request);
  Response state(const Request& request, const std::string& participant);
  Response answer(const Request& request, const std::string& participant, const std::string& index);
  Response admin(const Request& request, const std::string& what);
  // A participant's live session, locked and in step with its database row, for one request.
  struct Held {
    std::shared_ptr<Live> live;
    std::unique_lock<std::mutex> lock;
  };
  // 404 for no session, 401 for a request without its secret; nothing: go on.
  std::optional<Response> refuse_unauthorised(const std::optional<SessionRow>& row, const Request& request,
                                              const std::string& participant) const;
  Held hold(const SessionRow& row);
  std::shared_ptr<Live> live(const std::string& participant);  // made on first use
  void sync(Live& live, const SessionRow& row);                // replays the database's lines when it is behind
  Response answer_next(Live& live, const std::string& participant, int index, const AnswerRequest& answer);
  // Drops a participant's live session (it ended): the map holds only sessions in progress.
  void forget(const std::string& participant);

  const experiment::StudyConfig& config_;
  const experiment::Sources& sources_;
  StudyStore& store_;
  ServiceOptions options_;
  std::mutex sessions_mutex_;
  std::map<std::string, std::shared_ptr<Live>> sessions_;
};

}  // namespace ballistic::server
