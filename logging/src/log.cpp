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

#include "ballistic/core/atomic_file.h"

namespace ballistic::logging {

using nlohmann::json;

namespace {

// The trial record's schema, written once: each field's name beside the member it holds. The
// JSON line, its reader and the CSV columns all walk this list in this order.
template <class Record, class Visit>
void for_each_field(Record& r, Visit&& visit) {
  visit("index", r.index);
  visit("block", r.block);
  visit("condition", r.condition);
  visit("staircase", r.staircase);
  visit("level", r.level);
  visit("level_unit", r.level_unit);
  visit("error", r.error);
  visit("error_horizontal", r.error_horizontal);
  visit("error_vertical", r.error_vertical);
  visit("error_gravity", r.error_gravity);
  visit("source", r.source);
  visit("kind", r.kind);
  visit("interval_with_error", r.interval_with_error);
  visit("put_back", r.put_back);
  visit("response", r.response);
  visit("positive", r.positive);
  visit("rating", r.rating);
  visit("reaction_time", r.reaction_time);
  visit("dropped_frames", r.dropped_frames);
  visit("started", r.started);
  visit("ended", r.ended);
}

// The manifest's schema, likewise.
template <class M, class Visit>
void for_each_field_of_manifest(M& m, Visit&& visit) {
  visit("study", m.study);
  visit("participant", m.participant);
  visit("session", m.session);
  visit("config", m.config);
  visit("config_hash", m.config_hash);
  visit("seed", m.seed);
  visit("program_version", m.program_version);
  visit("git_commit", m.git_commit);
  visit("mode", m.mode);
  visit("display", m.display);
  visit("started", m.started);
  visit("ended", m.ended);
  visit("state", m.state);
  visit("trials", m.trials);
}

// One CSV field (RFC 4180): quoted when it holds a comma, a quote or a line break, with quotes
// doubled.
std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + '"';
}

std::string csv_value(const std::string& s) { return csv_field(s); }
std::string csv_value(bool b) { return b ? "1" : "0"; }
std::string csv_value(int i) { return std::to_string(i); }
std::string csv_value(double d) {
  std::ostringstream out;
  out.precision(17);
  out << d;
  return out.str();
}

}  // namespace

std::string to_json_line(const TrialRecord& r) {
  json j = json::object();
  for_each_field(r, [&](const char* key, const auto& field) { j[key] = field; });
  return j.dump();
}

TrialRecord from_json_line(std::string_view line) {
  json j;
  try {
    j = json::parse(line);
  } catch (const json::exception&) {
    throw std::invalid_argument("not a JSON object");
  }
  if (!j.is_object()) throw std::invalid_argument("not a JSON object");
  TrialRecord r;
  for_each_field(r, [&](const char* key, auto& field) {
    if (!j.contains(key)) throw std::invalid_argument(std::string("missing field '") + key + "'");
    try {
      j.at(key).get_to(field);
    } catch (const json::exception&) {
      throw std::invalid_argument(std::string("field '") + key + "' has the wrong type");
    }
  });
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
  json j = json::object();
  for_each_field_of_manifest(m, [&](const char* key, const auto& field) { j[key] = field; });
  core::write_file_atomically(path, j.dump(2) + "\n");
}

Manifest read_manifest(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path.string() + ": no manifest");
  try {
    const json j = json::parse(in);
    Manifest m;
    for_each_field_of_manifest(m, [&](const char* key, auto& field) { j.at(key).get_to(field); });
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
  std::string out = "study,participant,session";
  TrialRecord header;
  for_each_field(header, [&](const char* key, const auto&) { out += ','; out += key; });
  out += '\n';
  for (const CsvRow& row : rows) {
    out += csv_field(row.study) + ',' + csv_field(row.participant) + ',' + csv_field(row.session);
    for_each_field(row.trial, [&](const char*, const auto& field) { out += ',' + csv_value(field); });
    out += '\n';
  }
  core::write_file_atomically(path, out);
}

}  // namespace ballistic::logging
