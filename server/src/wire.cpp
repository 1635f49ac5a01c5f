#include "ballistic/server/wire.h"

#include <cmath>
#include <set>

#include <nlohmann/json.hpp>

#include "ballistic/core/numbers.h"

namespace ballistic::server {
namespace {

using nlohmann::json;

json parse_object(std::string_view body, const std::set<std::string>& known) {
  if (body.size() > kMaxBodyBytes) throw BadRequest("the body is larger than " + std::to_string(kMaxBodyBytes) + " bytes");
  json j = json::parse(body.begin(), body.end(), nullptr, false);
  if (j.is_discarded()) throw BadRequest("the body is not JSON");
  if (!j.is_object()) throw BadRequest("the body is not a JSON object");
  for (const auto& [key, value] : j.items())
    if (!known.count(key)) throw BadRequest("unknown field '" + key + "'");
  return j;
}

std::string text(const json& j, const char* key, std::size_t max, bool required) {
  if (!j.contains(key)) {
    if (required) throw BadRequest(std::string("field '") + key + "' is missing");
    return "";
  }
  const json& v = j.at(key);
  if (!v.is_string()) throw BadRequest(std::string("field '") + key + "' is not a string");
  const std::string s = v.get<std::string>();
  if (s.size() > max) throw BadRequest(std::string("field '") + key + "' is longer than " + std::to_string(max) + " bytes");
  return s;
}

int integer(const json& j, const char* key, int lo, int hi, int otherwise) {
  if (!j.contains(key)) return otherwise;
  const json& v = j.at(key);
  const bool too_large = v.is_number_unsigned() && v.get<unsigned long long>() > static_cast<unsigned long long>(hi);
  if (!v.is_number_integer() || too_large || v.get<long long>() < lo || v.get<long long>() > hi)
    throw BadRequest(std::string("field '") + key + "' is not an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return static_cast<int>(v.get<long long>());
}

double seconds(const json& j, const char* key, double hi) {
  if (!j.contains(key)) return 0;
  const json& v = j.at(key);
  if (!v.is_number() || !std::isfinite(v.get<double>()) || v.get<double>() < 0 || v.get<double>() > hi)
    throw BadRequest(std::string("field '") + key + "' is not a number of seconds in [0, " + std::to_string(static_cast<long>(hi)) + "]");
  return v.get<double>();
}

std::vector<logging::KeyEvent> key_events(const json& v) {
  if (!v.is_array() || v.size() > 100) throw BadRequest("field 'anticipations' is not a list of at most 100 keys");
  std::vector<logging::KeyEvent> out;
  for (const json& k : v) {
    if (!k.is_object() || !k.contains("key") || !k.contains("time") || k.size() != 2)
      throw BadRequest("field 'anticipations' holds an entry that is not {\"key\": K, \"time\": T}");
    out.push_back({text(k, "key", 32, true), seconds(k, "time", 3600)});
  }
  return out;
}

}  // namespace

bool valid_secret(std::string_view s) {
  if (s.size() < 32 || s.size() > 128) return false;
  for (char c : s)
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
  return true;
}

StartRequest parse_start_request(std::string_view body) {
  const json j = parse_object(body, {"participant", "secret", "display", "observer"});
  StartRequest r;
  r.participant = text(j, "participant", 64, true);
  r.secret = text(j, "secret", 128, false);
  if (j.contains("secret") && !valid_secret(r.secret)) throw BadRequest("field 'secret' is not 32-128 lower-case hex digits");
  r.display = text(j, "display", 200, false);
  r.observer = text(j, "observer", 200, false);
  if (j.contains("observer") && r.observer.empty()) throw BadRequest("field 'observer' is empty: leave it out for a person");
  return r;
}

std::string to_json(const StartRequest& r) {
  json j{{"participant", r.participant}};
  if (!r.secret.empty()) j["secret"] = r.secret;
  if (!r.display.empty()) j["display"] = r.display;
  if (!r.observer.empty()) j["observer"] = r.observer;
  return j.dump();
}

// A browser's refresh statistics: every field there, each in its range.
logging::FrameStats frame_stats(const json& v) {
  if (!v.is_object()) throw BadRequest("field 'frames' is not an object");
  for (const auto& [key, value] : v.items())
    if (key != "refresh_rate" && key != "mean_interval" && key != "sd_interval" && key != "longer_than_1_5" && key != "longer_than_1_2" &&
        key != "refresh_times")
      throw BadRequest("field 'frames." + key + "' is not part of the API");
  const auto number = [&v](const char* key, double lo, double hi) {
    if (!v.contains(key) || !v.at(key).is_number() || !(v.at(key).get<double>() >= lo && v.at(key).get<double>() <= hi))
      throw BadRequest(std::string("field 'frames.") + key + "' is not a number in [" + core::shortest_text(lo) + ", " + core::shortest_text(hi) + "]");
    return v.at(key).get<double>();
  };
  logging::FrameStats f;
  f.refresh_rate = number("refresh_rate", 1, 1000);
  f.mean_interval = number("mean_interval", 0, 60);
  f.sd_interval = number("sd_interval", 0, 60);
  f.longer_than_1_5 = static_cast<int>(number("longer_than_1_5", 0, 100000));
  f.longer_than_1_2 = static_cast<int>(number("longer_than_1_2", 0, 100000));
  if (f.longer_than_1_5 != v.at("longer_than_1_5").get<double>() || f.longer_than_1_2 != v.at("longer_than_1_2").get<double>())
    throw BadRequest("fields 'frames.longer_than_1_5' and 'frames.longer_than_1_2' count frames: whole numbers");
  if (!v.contains("refresh_times") || !v.at("refresh_times").is_array() || v.at("refresh_times").size() > 100000)
    throw BadRequest("field 'frames.refresh_times' is not a list of at most 100000 times");
  double last = 0;
  for (const json& t : v.at("refresh_times")) {
    if (!t.is_number() || !(t.get<double>() >= last && t.get<double>() <= 3600))
      throw BadRequest("field 'frames.refresh_times' holds a time that is not a number of seconds in [previous, 3600]");
    last = t.get<double>();
    f.refresh_times.push_back(last);
  }
  return f;
}

AnswerRequest parse_answer_request(std::string_view body) {
  const json j = parse_object(body, {"response", "rating", "reaction_time", "dropped_frames", "started", "ended", "anticipations", "reshown", "frames"});
  AnswerRequest r;
  r.response = text(j, "response", 16, true);
  r.rating = integer(j, "rating", -1, 9, -1);
  r.reaction_time = seconds(j, "reaction_time", 3600);
  r.dropped_frames = integer(j, "dropped_frames", 0, 100000, 0);
  r.started = seconds(j, "started", 1e7);
  r.ended = seconds(j, "ended", 1e7);
  if (r.ended < r.started) throw BadRequest("field 'ended' is before 'started'");
  if (j.contains("anticipations")) r.anticipations = key_events(j.at("anticipations"));
  if (j.contains("reshown")) r.reshown = integer(j, "reshown", 0, 1000, 0);
  if (j.contains("frames")) r.frames = frame_stats(j.at("frames"));
  return r;
}

AnswerRequest answer_of(const logging::TrialRecord& t) {
  return {t.response, t.rating, t.reaction_time, t.dropped_frames, t.started, t.ended, t.anticipations, t.reshown, t.frames};
}

std::string to_json(const AnswerRequest& r) {
  json j{{"response", r.response}, {"rating", r.rating}, {"reaction_time", r.reaction_time}, {"dropped_frames", r.dropped_frames},
         {"started", r.started}, {"ended", r.ended}};
  if (r.anticipations) {
    json keys = json::array();
    for (const logging::KeyEvent& k : *r.anticipations) keys.push_back({{"key", k.key}, {"time", k.time}});
    j["anticipations"] = keys;
  }
  if (r.reshown) j["reshown"] = *r.reshown;
  if (r.frames)
    j["frames"] = {{"refresh_rate", r.frames->refresh_rate},       {"mean_interval", r.frames->mean_interval},
                   {"sd_interval", r.frames->sd_interval},         {"longer_than_1_5", r.frames->longer_than_1_5},
                   {"longer_than_1_2", r.frames->longer_than_1_2}, {"refresh_times", r.frames->refresh_times}};
  return j.dump();
}

}  // namespace ballistic::server
