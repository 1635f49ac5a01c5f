#include "ballistic/server/participate.h"

#include <httplib.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <random>
#include <system_error>
#include <thread>

#include <nlohmann/json.hpp>

#include "ballistic/experiment/config.h"
#include "ballistic/experiment/session.h"
#include "ballistic/server/wire.h"

namespace ballistic::server {
namespace {

using nlohmann::json;

struct Reply {
  int status = 0;
  json body;
};

// One participant's requests: a server at random for each, sent again with backoff while no
// server answers or one answers 5xx.
class Remote {
 public:
  Remote(const ParticipateOptions& o, std::uint64_t seed, std::atomic<long>& retries) : o_(o), rng_(seed), retries_(retries) {}

  Reply call(const std::string& method, const std::string& path, const std::string& body, const std::string& secret) {
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::duration<double>(o_.patience);
    std::string last = "no answer";
    for (int attempt = 0;; ++attempt) {
      // A connection per request: measured faster here than one kept open per server (2100 against
      // 1500 answers/s at 200 participants), whose idle connections hold the server's threads.
      httplib::Client client(o_.urls[std::uniform_int_distribution<std::size_t>(0, o_.urls.size() - 1)(rng_)]);
      client.set_connection_timeout(2);
      client.set_read_timeout(60);
      httplib::Headers headers;
      if (!secret.empty()) headers.emplace("Authorization", "Bearer " + secret);
      const httplib::Result r = method == "GET"    ? client.Get(path.c_str(), headers)
                                : method == "PUT" ? client.Put(path.c_str(), headers, body, "application/json")
                                                  : client.Post(path.c_str(), headers, body, "application/json");
      if (r && r->status < 500) {
        Reply out{r->status, json::parse(r->body, nullptr, false)};
        if (out.body.is_discarded()) throw std::runtime_error(method + " " + path + ": the server's answer is not JSON");
        return out;
      }
      last = r ? "HTTP " + std::to_string(r->status) + " " + r->body : httplib::to_string(r.error());
      if (std::chrono::steady_clock::now() > give_up)
        throw std::runtime_error(method + " " + path + ": no server answered for " + std::to_string(static_cast<int>(o_.patience)) +
                                 " s (" + last + ")");
      ++retries_;
      const double wait = std::min(2.0, 0.02 * std::pow(2.0, std::min(attempt, 7))) * std::uniform_real_distribution<double>(0.5, 1.0)(rng_);
      std::this_thread::sleep_for(std::chrono::duration<double>(wait));
    }
  }

 private:
  const ParticipateOptions& o_;
  std::mt19937_64 rng_;
  std::atomic<long>& retries_;
};

std::string secret_for(std::uint64_t seed) {
  std::mt19937_64 rng(seed ^ std::random_device{}());
  char hex[65];
  for (int i = 0; i < 4; ++i) std::snprintf(hex + 16 * i, 17, "%016llx", static_cast<unsigned long long>(rng()));
  return std::string(hex, 64);
}

// The server's next trial against the one this participant's engine plans.
void check_same_plan(const experiment::PlannedTrial* mine, const json& served, const experiment::Sources& sources) {
  if (!mine || served.is_null()) {
    if (mine || !served.is_null())
      throw std::runtime_error(mine ? "the server ended the session before simulate would have" : "the server plans a trial simulate would not");
    return;
  }
  const bool same = served.at("index") == mine->index && served.at("level") == mine->level &&
                    served.at("source") == sources.names[static_cast<std::size_t>(mine->source)] &&
                    served.at("interval_with_error") == mine->interval_with_error &&
                    served.at("condition") == (mine->condition ? mine->condition->id : "");
  if (!same) throw std::runtime_error("trial " + std::to_string(mine->index) + ": the server plans " + served.dump() + ", simulate another");
}

// One participant's whole session. Returns the answers acknowledged.
long run_one(const ParticipateOptions& o, const experiment::StudyConfig& c, const experiment::Sources& sources, const std::string& id,
             int index, std::atomic<long>& retries, std::vector<double>& answer_seconds) {
  const std::uint64_t stream = experiment::participant_stream(id);
  Remote remote(o, stream, retries);
  const std::string secret = secret_for(stream);
  Reply started = remote.call("POST", "/api/v1/sessions", to_json(StartRequest{id, secret, "none", ""}), "");
  if (started.status != 200 && started.status != 201)
    throw std::runtime_error("start: HTTP " + std::to_string(started.status) + ": " + started.body.value("error", std::string()));
  experiment::SessionEngine engine(c, sources, stream);
  for (const json& r : started.body.at("records")) engine.replay(logging::from_json_line(r.dump()));
  auto responder = experiment::make_simulated_responder(c, index);
  experiment::TrialPresenter presenter(sources, *responder);
  json next = started.body.at("next");
  long answers = 0;
  const std::string path = "/api/v1/sessions/" + id + "/trials/";
  auto next_start = std::chrono::steady_clock::now();
  while (true) {
    std::this_thread::sleep_until(next_start);
    next_start += std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(o.pace));
    const experiment::PlannedTrial* t = engine.next();
    check_same_plan(t, next, sources);
    if (!t) return answers;
    const auto shown = presenter.show(*t, engine.rng());
    if (!shown) throw std::runtime_error("the simulated participant quit");
    const int index = t->index;
    const std::string body = to_json(answer_of(engine.answer(shown->first, shown->second).record));  // sent as the record holds it
    const auto sent = std::chrono::steady_clock::now();
    const Reply r = remote.call("PUT", path + std::to_string(index), body, secret);
    answer_seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - sent).count());
    if (r.status != 200)
      throw std::runtime_error("trial " + std::to_string(index) + ": HTTP " + std::to_string(r.status) + ": " + r.body.value("error", std::string()));
    next = r.body.at("next");
    ++answers;
  }
}

}  // namespace

ParticipateResult participate(const ParticipateOptions& o) {
  if (o.urls.empty()) throw std::invalid_argument("participate: no server URL");
  std::atomic<long> retries{0};
  Remote first(o, 1, retries);
  const Reply study = first.call("GET", "/api/v1/study", "", "");
  if (study.status != 200 || !study.body.contains("config"))
    throw std::runtime_error("GET /api/v1/study: HTTP " + std::to_string(study.status) + ", not a ballistic study server's answer");
  const experiment::StudyConfig c = experiment::parse_config(study.body.at("config").get<std::string>(), "served-study.toml");
  const experiment::Sources sources = experiment::load_sources(c);

  ParticipateResult result;
  std::mutex mutex;
  const auto began = std::chrono::steady_clock::now();
  std::vector<std::thread> threads;
  const auto one = [&](std::size_t i) {
    std::vector<double> seconds;
    try {
      const long n = run_one(o, c, sources, o.participants[i], o.indices[i], retries, seconds);
      std::lock_guard<std::mutex> lock(mutex);
      result.answers += n;
      ++result.complete;
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> lock(mutex);
      result.failures.push_back(o.participants[i] + ": " + e.what());
    }
    std::lock_guard<std::mutex> lock(mutex);
    result.answer_seconds.insert(result.answer_seconds.end(), seconds.begin(), seconds.end());
  };
  for (std::size_t i = 0; i < o.participants.size(); ++i) {
    try {
      threads.emplace_back(one, i);
    } catch (const std::system_error& e) {  // no more threads: those started finish, the rest are said to have failed
      std::lock_guard<std::mutex> lock(mutex);
      for (std::size_t k = i; k < o.participants.size(); ++k) result.failures.push_back(o.participants[k] + ": not started (" + e.what() + ")");
      break;
    }
  }
  for (std::thread& t : threads) t.join();
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count();
  result.retries = retries.load();
  return result;
}

}  // namespace ballistic::server
