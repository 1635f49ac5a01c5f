#include "ballistic/logging/log.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace ballistic::logging {

using nlohmann::json;

std::string to_json_line(const TrialRecord& r) {
  return json{{"index", r.index},
              {"block", r.block},
              {"condition", r.condition},
              {"staircase", r.staircase},
              {"level", r.level},
              {"level_unit", r.level_unit},
              {"error", r.error},
              {"error_horizontal", r.error_horizontal},
              {"error_vertical", r.error_vertical},
              {"error_gravity", r.error_gravity},
              {"source", r.source},
              {"kind", r.kind},
              {"interval_with_error", r.interval_with_error},
              {"put_back", r.put_back},
              {"response", r.response},
              {"positive", r.positive},
              {"rating", r.rating},
              {"reaction_time", r.reaction_time},
              {"dropped_frames", r.dropped_frames},
              {"started", r.started},
              {"ended", r.ended}}
      .dump();
}

TrialRecord from_json_line(std::string_view line) {
  json j;
  try {
    j = json::parse(line);
  } catch (const json::exception&) {
    throw std::invalid_argument("not a JSON object");
  }
  TrialRecord r;
  const auto get = [&](const char* key, auto& field) {
    if (!j.contains(key)) throw std::invalid_argument(std::string("missing field '") + key + "'");
    try {
      j.at(key).get_to(field);
    } catch (const json::exception&) {
      throw std::invalid_argument(std::string("field '") + key + "' has the wrong type");
    }
  };
  get("index", r.index);
  get("block", r.block);
  get("condition", r.condition);
  get("staircase", r.staircase);
  get("level", r.level);
  get("level_unit", r.level_unit);
  get("error", r.error);
  get("error_horizontal", r.error_horizontal);
  get("error_vertical", r.error_vertical);
  get("error_gravity", r.error_gravity);
  get("source", r.source);
  get("kind", r.kind);
  get("interval_with_error", r.interval_with_error);
  get("put_back", r.put_back);
  get("response", r.response);
  get("positive", r.positive);
  get("rating", r.rating);
  get("reaction_time", r.reaction_time);
  get("dropped_frames", r.dropped_frames);
  get("started", r.started);
  get("ended", r.ended);
  return r;
}

TrialLog::TrialLog(const std::filesystem::path& path) : path_(path) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd_ < 0) throw std::runtime_error(path.string() + ": cannot be opened for appending (" + std::strerror(errno) + ")");
}

TrialLog::~TrialLog() {
  if (fd_ >= 0) ::close(fd_);
}

void TrialLog::append(const TrialRecord& r) {
  std::string line = to_json_line(r);
  line += '\n';
  std::size_t done = 0;
  while (done < line.size()) {
    const ssize_t n = ::write(fd_, line.data() + done, line.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error(path_.string() + ": write failed (" + std::strerror(errno) + ")");
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd_) != 0) throw std::runtime_error(path_.string() + ": fsync failed (" + std::strerror(errno) + ")");
}

RecoveredLog read_log(const std::filesystem::path& path) {
  RecoveredLog out;
  std::ifstream in(path, std::ios::binary);
  if (!in) return out;
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  std::size_t pos = 0;
  int line_no = 0;
  while (pos < text.size()) {
    const std::size_t nl = text.find('\n', pos);
    ++line_no;
    const bool last = nl == std::string::npos || nl + 1 >= text.size();
    const std::string_view line(text.data() + pos, (nl == std::string::npos ? text.size() : nl) - pos);
    try {
      if (nl == std::string::npos) throw std::invalid_argument("no newline at the end");
      out.trials.push_back(from_json_line(line));
      out.valid_bytes = nl + 1;
    } catch (const std::invalid_argument& e) {
      if (!last) throw std::runtime_error(path.string() + ":" + std::to_string(line_no) + ": " + e.what());
      out.torn = true;
      out.warning = path.string() + ":" + std::to_string(line_no) + ": the last record was cut short (" + e.what() +
                    ") and is dropped; that trial will be run again";
      break;
    }
    pos = nl + 1;
  }
  return out;
}

void truncate_log(const std::filesystem::path& path, std::size_t valid_bytes) {
  if (::truncate(path.c_str(), static_cast<off_t>(valid_bytes)) != 0)
    throw std::runtime_error(path.string() + ": cannot be repaired (" + std::strerror(errno) + ")");
}

std::string fnv1a_hex(std::string_view text) {
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : text) { h ^= c; h *= 1099511628211ULL; }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

void write_manifest(const std::filesystem::path& path, const Manifest& m) {
  const json j{{"study", m.study},
               {"participant", m.participant},
               {"session", m.session},
               {"config", m.config},
               {"config_hash", m.config_hash},
               {"seed", m.seed},
               {"program_version", m.program_version},
               {"git_commit", m.git_commit},
               {"mode", m.mode},
               {"display", m.display},
               {"started", m.started},
               {"ended", m.ended},
               {"state", m.state},
               {"trials", m.trials}};
  std::filesystem::path tmp = path;
  tmp += ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << j.dump(2) << '\n';
    out.flush();
    if (!out) throw std::runtime_error(path.string() + ": cannot be written");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw std::runtime_error(path.string() + ": cannot be written (" + ec.message() + ")");
}

Manifest read_manifest(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path.string() + ": no manifest");
  try {
    const json j = json::parse(in);
    Manifest m;
    m.study = j.at("study");
    m.participant = j.at("participant");
    m.session = j.at("session");
    m.config = j.at("config");
    m.config_hash = j.at("config_hash");
    m.seed = j.at("seed");
    m.program_version = j.at("program_version");
    m.git_commit = j.at("git_commit");
    m.mode = j.at("mode");
    m.display = j.at("display");
    m.started = j.at("started");
    m.ended = j.at("ended");
    m.state = j.at("state");
    m.trials = j.at("trials");
    return m;
  } catch (const json::exception& e) {
    throw std::runtime_error(path.string() + ": not a session manifest (" + e.what() + ")");
  }
}

bool valid_participant_id(std::string_view id) {
  if (id.empty() || id.size() > 64) return false;
  for (char c : id)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_')) return false;
  return true;
}

std::filesystem::path create_session(const std::filesystem::path& out, const std::string& study, const std::string& participant) {
  if (!valid_participant_id(participant))
    throw std::invalid_argument("participant id '" + participant + "' may hold only letters, digits, '-' and '_' (1-64)");
  if (!valid_participant_id(study)) throw std::invalid_argument("study name '" + study + "' may hold only letters, digits, '-' and '_'");
  const std::filesystem::path base = out / study / participant;
  std::error_code ec;
  std::filesystem::create_directories(base, ec);
  if (ec) throw std::runtime_error(base.string() + ": cannot create (" + ec.message() + ")");
  for (int i = 1; i < 100000; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "session-%03d", i);
    const std::filesystem::path dir = base / name;
    if (::mkdir(dir.c_str(), 0755) == 0) return dir;  // atomic: never an existing one
    if (errno != EEXIST) throw std::runtime_error(dir.string() + ": cannot create (" + std::strerror(errno) + ")");
  }
  throw std::runtime_error(base.string() + ": too many sessions");
}

std::optional<std::filesystem::path> latest_session(const std::filesystem::path& out, const std::string& study,
                                                    const std::string& participant) {
  const std::filesystem::path base = out / study / participant;
  std::error_code ec;
  if (!std::filesystem::is_directory(base, ec)) return std::nullopt;
  std::optional<std::filesystem::path> best;
  for (const auto& e : std::filesystem::directory_iterator(base, ec))
    if (e.is_directory() && e.path().filename().string().rfind("session-", 0) == 0)
      if (!best || e.path().filename() > best->filename()) best = e.path();
  return best;
}

void write_trials_csv(const std::filesystem::path& path, const std::vector<CsvRow>& rows) {
  std::filesystem::path tmp = path;
  tmp += ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << "study,participant,session,index,block,condition,staircase,level,level_unit,error,error_horizontal,error_vertical,error_gravity,source,"
           "kind,interval_with_error,put_back,response,positive,rating,reaction_time,dropped_frames,started,ended\n";
    out.precision(17);
    for (const CsvRow& row : rows) {
      const TrialRecord& r = row.trial;
      out << row.study << ',' << row.participant << ',' << row.session << ',' << r.index << ',' << r.block << ',' << r.condition << ',' << r.staircase << ',' << r.level << ',' << r.level_unit
          << ',' << r.error << ',' << r.error_horizontal << ',' << r.error_vertical << ',' << r.error_gravity << ','
          << r.source << ',' << r.kind << ',' << r.interval_with_error << ',' << (r.put_back ? 1 : 0) << ',' << r.response
          << ',' << (r.positive ? 1 : 0) << ',' << r.rating << ',' << r.reaction_time << ',' << r.dropped_frames << ','
          << r.started << ',' << r.ended << '\n';
    }
    if (!out) throw std::runtime_error(path.string() + ": cannot be written");
  }
  std::filesystem::rename(tmp, path);
}

}  // namespace ballistic::logging
