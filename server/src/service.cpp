#include "ballistic/server/service.h"

#include "ballistic/experiment/participant_texts.h"

#include <functional>
#include <random>
#include <vector>

#include <nlohmann/json.hpp>

#include "ballistic/experiment/session.h"
#include "ballistic/server/wire.h"
#include "ballistic/staircase/observer.h"
#include "ballistic/stimulus/perturb.h"

namespace ballistic::server {
namespace {

using nlohmann::json;

// (Bytes that are not UTF-8, from a path a client sent, are replaced rather than thrown on.)
Response reply(int status, const json& body) { return {status, body.dump(-1, ' ', false, json::error_handler_t::replace)}; }
Response refuse(int status, const std::string& message) { return reply(status, json{{"error", message}}); }

std::vector<std::string> split_path(const std::string& path) {
  std::vector<std::string> parts;
  std::size_t at = 0;
  while (at < path.size()) {
    const std::size_t slash = path.find('/', at);
    const std::size_t end = slash == std::string::npos ? path.size() : slash;
    if (end > at) parts.push_back(path.substr(at, end - at));
    at = end + 1;
  }
  return parts;
}

// Compares two secrets in time that does not depend on where they differ.
bool same_secret(const std::string& a, const std::string& b) {
  if (a.size() != b.size() || a.empty()) return false;
  unsigned char d = 0;
  for (std::size_t i = 0; i < a.size(); ++i) d |= static_cast<unsigned char>(a[i] ^ b[i]);
  return d == 0;
}

std::string bearer(const std::string& authorization) {
  const std::string prefix = "Bearer ";
  return authorization.rfind(prefix, 0) == 0 ? authorization.substr(prefix.size()) : "";
}

std::string new_secret() {
  std::random_device device;
  std::string s;
  const char* hex = "0123456789abcdef";
  for (int i = 0; i < 16; ++i) {
    const unsigned v = device();
    for (int k = 0; k < 4; ++k) s += hex[(v >> (4 * k)) & 15u];
  }
  return s;
}

// Everything a client needs to make and show trial `t`.
json trial_json(const experiment::PlannedTrial& t, const experiment::Sources& sources) {
  json j{{"index", t.index},
         {"kind", core::trial_kind_name(t.kind)},
         {"condition", t.condition ? t.condition->id : ""},
         {"level", t.level},
         {"unit", t.condition ? t.condition->unit() : ""},
         {"error",
          {{"variety", stimulus::variety_name(t.spec.variety)},
           {"horizontal", t.spec.horizontal},
           {"vertical", t.spec.vertical},
           {"gravity", t.spec.gravity},
           {"deseam", stimulus::deseam_name(t.spec.deseam)}}},
         {"source", sources.names[static_cast<std::size_t>(t.source)]},
         {"source_index", t.source},
         {"other_source", sources.names[static_cast<std::size_t>(t.other_source)]},
         {"other_source_index", t.other_source},
         {"interval_with_error", t.interval_with_error},
         {"render", core::render_name(t.render)}};
  return j;
}

// What the participant's page draws with: the study's display settings.
json display_json(const experiment::StudyConfig& c) {
  return json{{"width", c.width},
              {"height", c.height},
              {"content_rate", c.content_rate},
              {"timing_check", experiment::timing_policy_name(c.timing_check)},
              {"sphere_radius", c.sphere_radius},
              {"blur_samples", c.blur_samples},
              {"msaa", c.msaa},
              {"shadow_size", c.shadow_size}};
}

json next_json(experiment::SessionEngine& engine, const experiment::Sources& sources) {
  const experiment::PlannedTrial* t = engine.next();
  return t ? trial_json(*t, sources) : json(nullptr);
}

// The answer's meaning under the study's scheme, or a refusal naming what does not fit.
bool positive_of(const experiment::StudyConfig& c, const experiment::PlannedTrial& t, const AnswerRequest& a) {
  if (c.task == core::Task::TwoInterval) {
    if (a.response != "1" && a.response != "2") throw BadRequest("field 'response' must be \"1\" or \"2\" in a 2AFC study");
    if (a.rating != -1) throw BadRequest("field 'rating' must be -1 (or absent): the study takes no ratings");
    return a.response == std::to_string(t.interval_with_error);
  }
  if (a.response != "error" && a.response != "no error") throw BadRequest("field 'response' must be \"error\" or \"no error\"");
  if (c.rating() && a.rating < 0) throw BadRequest("field 'rating' must be 0-9: the study takes ratings");
  if (!c.rating() && a.rating != -1) throw BadRequest("field 'rating' must be -1 (or absent): the study takes no ratings");
  return a.response == "error";
}

json records_json(const std::vector<logging::TrialRecord>& records) {
  json out = json::array();
  for (const logging::TrialRecord& r : records) out.push_back(json::parse(logging::to_json_line(r)));
  return out;
}

}  // namespace

// A participant's session as this process holds it: the engine replayed from the database's
// records, and where its log's chain stands. Rebuilt whenever the database holds another count.
struct StudyService::Live {
  std::mutex mutex;
  std::unique_ptr<experiment::SessionEngine> engine;
  int stored = -1;  // trials the engine holds from the database (-1: to be rebuilt)
  std::uint32_t crc = 0;
  SessionRow row;
  stimulus::Motion modified;
  stimulus::StimulusWorkspace workspace;
};

StudyService::StudyService(const experiment::StudyConfig& config, const experiment::Sources& sources, StudyStore& store,
                           ServiceOptions options)
    : config_(config), sources_(sources), store_(store), options_(std::move(options)) {}

StudyService::~StudyService() = default;

Response StudyService::handle(const Request& request) noexcept {
  try {
    return route(request);
  } catch (const BadRequest& e) {
    return refuse(400, e.what());
  } catch (const DatabaseError& e) {
    return refuse(503, std::string("the database failed; nothing was stored, try again (") + e.what() + ")");
  } catch (const std::exception& e) {
    return refuse(500, e.what());
  }
}

Response StudyService::route(const Request& r) {
  if (r.body.size() > kMaxBodyBytes) return refuse(413, "the body is larger than " + std::to_string(kMaxBodyBytes) + " bytes");
  const std::vector<std::string> p = split_path(r.path);
  if (p.size() < 3 || p[0] != "api" || p[1] != "v1") return refuse(404, "no such route: " + r.path + " (the API is under /api/v1/)");
  const auto is = [&](std::size_t parts, const char* what) { return p.size() == parts && p[2] == what; };
  const char* method = nullptr;  // the one the route takes
  std::function<Response()> handler;
  if (is(3, "study")) method = "GET", handler = [&] { return study(); };
  else if (is(3, "sessions")) method = "POST", handler = [&] { return start(r); };
  else if (is(4, "sessions")) method = "GET", handler = [&] { return state(r, p[3]); };
  else if (is(6, "sessions") && p[4] == "trials") method = "PUT", handler = [&] { return answer(r, p[3], p[5]); };
  else if (is(4, "admin")) method = "GET", handler = [&] { return admin(r, p[3]); };
  if (!handler) return refuse(404, "no such route: " + r.path);
  if (r.method != method) return refuse(405, "use " + std::string(method) + " for " + r.path);
  if ((is(4, "sessions") || is(6, "sessions")) && !logging::valid_participant_id(p[3]))
    return refuse(404, "no such participant: an id holds only " + std::string(logging::id_rule()));
  return handler();
}

Response StudyService::study() const {
  return reply(200, json{{"api", 1},
                         {"study", config_.name},
                         {"task", core::task_name(config_.task)},
                         {"response_scheme", experiment::response_scheme_name(config_.response)},
                         {"seed", config_.seed},
                         {"sources", sources_.names},
                         {"ratings", config_.rating()},
                         {"simulate_in_browser", config_.simulate_in_browser},
                         {"completion_url", config_.completion_url},
                         {"breaks", config_.breaks},
                         {"training_feedback", config_.training_feedback},
                         {"display", display_json(config_)},
                         {"texts", experiment::texts_by_name(experiment::participant_texts(config_))},
                         {"config", config_.text}});
}

Response StudyService::start(const Request& r) {
  const StartRequest s = parse_start_request(r.body);
  if (!logging::valid_participant_id(s.participant))
    throw BadRequest("participant id '" + s.participant + "' may hold only " + std::string(logging::id_rule()));
  if (!s.observer.empty() && !config_.simulate_in_browser)
    return refuse(403, "this study takes no simulated participants in the page ([simulation] in_browser = true allows them)");
  if (!s.observer.empty()) try {
      staircase::parse_observer(s.observer);
    } catch (const std::invalid_argument& e) {
      throw BadRequest(std::string("field 'observer': ") + e.what());
    }
  std::optional<SessionRow> row = store_.session(config_.name, s.participant);
  bool created = false;
  if (!row) {
    SessionRow fresh;
    fresh.study = config_.name;
    fresh.participant = s.participant;
    fresh.secret = s.secret.empty() ? new_secret() : s.secret;
    fresh.manifest = logging::manifest_text(
        experiment::begin_manifest(config_, sources_, s.participant, fresh.session, s.observer.empty() ? options_.mode : "simulated online",
                                   (s.observer.empty() ? "" : "observer " + s.observer + " in ") + (s.display.empty() ? "none" : s.display)));
    created = store_.create_session(fresh);
    row = created ? fresh : store_.session(config_.name, s.participant);  // made by another request just now
    if (!row) throw DatabaseError("the session was neither made nor found");
  }
  if (row->state != "running")
    return refuse(409, "participant " + s.participant + " has " + row->state + " " + row->session + " of " + config_.name +
                           "; a participant takes part once");
  if (!created && !same_secret(s.secret, row->secret))
    return refuse(409, "participant " + s.participant + " has a session in progress; resume it with its secret");
  const Held held = hold(*row);
  const Live* l = held.live.get();
  return reply(created ? 201 : 200, json{{"participant", s.participant},
                                         {"session", row->session},
                                         {"secret", row->secret},
                                         {"trials", l->stored},
                                         {"records", records_json(l->engine->records())},
                                         {"next", next_json(*l->engine, sources_)}});
}

std::shared_ptr<StudyService::Live> StudyService::live(const std::string& participant) {
  std::lock_guard<std::mutex> lock(sessions_mutex_);
  std::shared_ptr<Live>& l = sessions_[participant];
  if (!l) l = std::make_shared<Live>();
  return l;
}

void StudyService::sync(Live& l, const SessionRow& row) {
  l.row = row;
  if (l.engine && l.stored == row.trials) return;
  const std::vector<std::string> lines = store_.trial_lines(row.study, row.participant);
  auto engine = std::make_unique<experiment::SessionEngine>(config_, sources_, experiment::participant_stream(row.participant));
  std::uint32_t crc = 0;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    std::uint32_t line_crc = 0;
    try {
      engine->replay(logging::unseal_line(lines[i], crc, line_crc));
    } catch (const std::exception& e) {
      throw std::runtime_error("the database's trial " + std::to_string(i) + " of participant " + row.participant + " does not verify: " + e.what());
    }
    crc = line_crc;
  }
  l.engine = std::move(engine);
  l.stored = static_cast<int>(lines.size());
  l.crc = crc;
}

std::optional<Response> StudyService::refuse_unauthorised(const std::optional<SessionRow>& row, const Request& r,
                                                         const std::string& participant) const {
  if (!row) return refuse(404, "participant " + participant + " has no session");
  if (!same_secret(bearer(r.authorization), row->secret)) return refuse(401, "this session's secret is missing or wrong");
  return std::nullopt;
}

StudyService::Held StudyService::hold(const SessionRow& row) {
  Held h{live(row.participant), {}};
  h.lock = std::unique_lock<std::mutex>(h.live->mutex);
  sync(*h.live, row);
  return h;
}

Response StudyService::state(const Request& r, const std::string& participant) {
  const std::optional<SessionRow> row = store_.session(config_.name, participant);
  if (std::optional<Response> refused = refuse_unauthorised(row, r, participant)) return *refused;
  const Held held = hold(*row);
  const Live* l = held.live.get();
  return reply(200, json{{"participant", participant},
                         {"session", row->session},
                         {"state", row->state},
                         {"trials", l->stored},
                         {"records", records_json(l->engine->records())},
                         {"next", next_json(*l->engine, sources_)}});
}

Response StudyService::answer(const Request& r, const std::string& participant, const std::string& index_text) {
  if (index_text.empty() || index_text.size() > 6 || index_text.find_first_not_of("0123456789") != std::string::npos)
    return refuse(400, "trial index '" + index_text.substr(0, 16) + "' is not a number from 0 to 999999");
  const int index = std::stoi(index_text);
  const AnswerRequest a = parse_answer_request(r.body);
  const std::optional<SessionRow> row = store_.session(config_.name, participant);
  if (std::optional<Response> refused = refuse_unauthorised(row, r, participant)) return *refused;
  const Held held = hold(*row);
  Live& l = *held.live;
  Response out = answer_next(l, participant, index, a);
  if (l.row.state != "running" || l.engine->done()) forget(participant);  // ended: a later request rebuilds it from the database
  return out;
}

void StudyService::forget(const std::string& participant) {
  std::lock_guard<std::mutex> lock(sessions_mutex_);
  sessions_.erase(participant);
}

Response StudyService::answer_next(Live& l, const std::string& participant, int index, const AnswerRequest& a) {
  for (int attempt = 0;; ++attempt) {
    if (index < l.stored) {
      if (!(answer_of(l.engine->records()[static_cast<std::size_t>(index)]) == a))  // not a retry of what was sent
        return refuse(409, "trial " + std::to_string(index) + " is stored with another answer; nothing was changed");
      return reply(200, json{{"stored", false}, {"trials", l.stored}, {"next", next_json(*l.engine, sources_)}});
    }
    if (index > l.stored)
      return refuse(409, "trial " + std::to_string(index) + " is not the next: the session holds " + std::to_string(l.stored) +
                             " trials; answer trial " + std::to_string(l.stored));
    const experiment::PlannedTrial* t = l.engine->next();
    if (!t) return refuse(409, "the session is complete (" + std::to_string(l.stored) + " trials)");
    experiment::Answer answer;
    answer.positive = positive_of(config_, *t, a);
    answer.response = a.response;
    answer.rating = a.rating;
    answer.reaction_time = a.reaction_time;
    answer.dropped_frames = a.dropped_frames;
    answer.anticipations = a.anticipations;
    answer.reshown = a.reshown;
    answer.frames = a.frames;
    experiment::Presentation shown{a.started, a.ended, std::nullopt};
    if (stimulus::traits(t->spec.variety).gravity) {
      stimulus::apply_error(sources_.jumps[static_cast<std::size_t>(t->source)], t->spec, l.modified, l.workspace);
      shown.achieved_gravity = experiment::achieved_gravity(l.modified, t->spec);
    }
    l.stored = -1;  // the engine moves on now: until the database has the trial, it is out of step
    const experiment::Step step = l.engine->answer(answer, shown);
    std::uint32_t crc = 0;
    const std::string line = logging::seal_line(step.record, l.crc, crc);
    std::optional<SessionEnd> end;
    if (l.engine->done()) {  // the last trial: the session ends with it, complete, or aborted when cut short at max_trials
      logging::Manifest m = logging::parse_manifest(l.row.manifest);
      experiment::end_manifest(m, l.engine->records(), crc, l.engine->cut_short());
      end = SessionEnd{std::string(logging::session_state_name(m.state)), logging::manifest_text(m)};
    }
    if (store_.append_trial(config_.name, participant, index, line, crc, end ? &*end : nullptr)) {
      l.stored = index + 1;
      l.crc = crc;
      return reply(200, json{{"stored", true}, {"trials", l.stored}, {"block_ended", step.block_ended}, {"next", next_json(*l.engine, sources_)}});
    }
    // Another process stored trial `index` first: take the database's records and look again.
    const std::optional<SessionRow> row = store_.session(config_.name, participant);
    if (!row || attempt > 0) throw DatabaseError("the session changed while trial " + std::to_string(index) + " was stored");
    sync(l, *row);
  }
}

Response StudyService::admin(const Request& r, const std::string& what) {
  if (options_.admin_token.empty()) return refuse(403, "the admin endpoints are off: start serve with BALLISTIC_ADMIN_TOKEN set");
  if (!same_secret(bearer(r.authorization), options_.admin_token)) return refuse(401, "the admin token is missing or wrong");
  const std::vector<SessionRow> rows = store_.sessions(config_.name);
  if (what == "status") {
    int complete = 0;
    for (const SessionRow& s : rows) complete += s.state == "complete";
    return reply(200, json{{"study", config_.name},
                           {"sessions", rows.size()},
                           {"complete", complete},
                           {"running", static_cast<int>(rows.size()) - complete},
                           {"trials", store_.trial_count(config_.name)}});
  }
  if (what == "export") {
    json sessions = json::array();
    for (const SessionRow& s : rows)
      sessions.push_back({{"participant", s.participant}, {"session", s.session}, {"manifest", json::parse(s.manifest)},
                          {"lines", store_.trial_lines(s.study, s.participant)}});
    return reply(200, json{{"study", config_.name}, {"sessions", sessions}});
  }
  return refuse(404, "no such admin endpoint: " + what);
}

}  // namespace ballistic::server
