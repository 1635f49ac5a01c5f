#include "ballistic/core/numbers.h"
#include "ballistic/logging/log.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <utility>
#include <charconv>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <tuple>
#include <type_traits>
#include <cstring>
#include <ctime>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>
#include <zlib.h>

#include "ballistic/core/atomic_file.h"
#include "ballistic/core/file_read.h"
#include "ballistic/core/hash.h"
#include "ballistic/core/names.h"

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
  visit("render", r.render);
  visit("anticipations", r.anticipations);
  visit("fast", r.fast);
  visit("reshown", r.reshown);
  visit("other_source", r.other_source);
  visit("achieved_gravity", r.achieved_gravity);
  visit("frames", r.frames);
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
  visit("log_crc", m.log_crc);
  visit("repairs", m.repairs);
  visit("participant_stream", m.participant_stream);
  visit("put_backs", m.put_backs);
  visit("shown_late", m.shown_late);
  visit("response_scheme", m.response_scheme);
  visit("source_hashes", m.source_hashes);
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

constexpr core::NameTable<SessionState, 3> kStateNames{
    {{SessionState::Running, "running"}, {SessionState::Complete, "complete"}, {SessionState::Aborted, "aborted"}}};

// The enums of records as their names.
std::string name_of(core::TrialKind k) { return std::string(core::trial_kind_name(k)); }
std::string name_of(core::Render r) { return std::string(core::render_name(r)); }
std::string name_of(SessionState s) { return std::string(core::name_of(kStateNames, s)); }
template <class T>
concept Named = requires(T v) { name_of(v); };

std::string csv_value(const std::string& s) { return csv_field(s); }
template <Named E>
std::string csv_value(E e) { return name_of(e); }
std::string csv_value(bool b) { return b ? "1" : "0"; }
std::string csv_value(int i) { return std::to_string(i); }
// The shortest text that reads back as the same double (0.35, not 0.34999999999999998).
std::string csv_value(double d) {
  if (!std::isfinite(d)) return std::isnan(d) ? "nan" : d > 0 ? "inf" : "-inf";
  return core::shortest_text(d);
}
// Key presses as KEY@TIME;KEY@TIME (time in s).
std::string csv_value(const std::vector<KeyEvent>& keys) {
  std::string out;
  for (const KeyEvent& k : keys) out += (out.empty() ? "" : ";") + k.key + "@" + csv_value(k.time);
  return csv_field(out);
}
// Refresh statistics as rate=HZ;mean=S;sd=S;over_1.5=N;over_1.2=N (the times stay in the log).
std::string csv_value(const FrameStats& f) {
  return "rate=" + csv_value(f.refresh_rate) + ";mean=" + csv_value(f.mean_interval) + ";sd=" + csv_value(f.sd_interval) +
         ";over_1.5=" + csv_value(f.longer_than_1_5) + ";over_1.2=" + csv_value(f.longer_than_1_2);
}
template <class T>
std::string csv_value(const std::optional<T>& v) {
  return v ? csv_value(*v) : std::string();
}

template <class T>
constexpr bool is_optional = false;
template <class T>
constexpr bool is_optional<std::optional<T>> = true;

// A field into a JSON object (an enum by its name); an empty optional is left out.
template <class T>
void put(json& j, const char* key, const T& field) {
  if constexpr (is_optional<T>) {
    if (field) put(j, key, *field);
  } else if constexpr (Named<T>) {
    j[key] = name_of(field);
  } else {
    j[key] = field;
  }
}

}  // namespace

void to_json(json& j, const KeyEvent& k) { j = json{{"key", k.key}, {"time", k.time}}; }
void to_json(json& j, const FrameStats& f) {
  j = json{{"refresh_rate", f.refresh_rate}, {"mean_interval", f.mean_interval}, {"sd_interval", f.sd_interval},
           {"longer_than_1_5", f.longer_than_1_5}, {"longer_than_1_2", f.longer_than_1_2}, {"refresh_times", f.refresh_times}};
}

std::string to_json_line(const TrialRecord& r) {
  json j = json::object();
  for_each_field(r, [&](const char* key, const auto& field) { put(j, key, field); });
  return j.dump();
}

namespace {

// JSON values into fields, type and range checked first: nlohmann-json's own conversion of a
// float such as 1e300 to an integer is undefined behaviour.
bool read_value(const json& v, std::string& out) {
  if (!v.is_string()) return false;
  out = v.get<std::string>();
  return true;
}
bool read_value(const json& v, bool& out) {
  if (!v.is_boolean()) return false;
  out = v.get<bool>();
  return true;
}
bool read_value(const json& v, double& out) {
  if (!v.is_number()) return false;
  out = v.get<double>();
  return std::isfinite(out);
}
bool read_value(const json& v, int& out) {
  if (v.is_number_unsigned()) {
    const auto u = v.get<std::uint64_t>();
    if (u > static_cast<std::uint64_t>(std::numeric_limits<int>::max())) return false;
    out = static_cast<int>(u);
    return true;
  }
  if (!v.is_number_integer()) return false;
  const auto i = v.get<std::int64_t>();
  if (i < std::numeric_limits<int>::min() || i > std::numeric_limits<int>::max()) return false;
  out = static_cast<int>(i);
  return true;
}
bool read_value(const json& v, std::uint64_t& out) {
  if (!v.is_number_unsigned()) return false;  // negative and fractional numbers are not seeds
  out = v.get<std::uint64_t>();
  return true;
}
bool read_value(const json& v, std::vector<std::string>& out) {
  if (!v.is_array()) return false;
  out.clear();
  for (const json& e : v) {
    if (!e.is_string()) return false;
    out.push_back(e.get<std::string>());
  }
  return true;
}

// Source name -> hash: an object of 16-hex-digit strings.
bool read_value(const json& v, std::map<std::string, std::string>& out) {
  if (!v.is_object()) return false;
  out.clear();
  for (const auto& [name, hash] : v.items()) {
    if (!hash.is_string()) return false;
    const std::string h = hash.get<std::string>();
    if (h.size() != 16 || h.find_first_not_of("0123456789abcdef") != std::string::npos) return false;
    out[name] = h;
  }
  return true;
}

// An enum from its name: false for any other string.
template <class E, class Parse>
bool read_name(const json& v, E& out, Parse parse) {
  std::string name;
  if (!read_value(v, name)) return false;
  try {
    out = parse(name);
  } catch (const std::invalid_argument&) {
    return false;
  }
  return true;
}
bool read_value(const json& v, core::TrialKind& out) { return read_name(v, out, core::parse_trial_kind); }
bool read_value(const json& v, core::Render& out) { return read_name(v, out, core::parse_render); }
bool read_value(const json& v, SessionState& out) { return read_name(v, out, parse_session_state); }

bool read_value(const json& v, std::vector<KeyEvent>& out) {
  if (!v.is_array()) return false;
  out.clear();
  for (const json& e : v) {
    KeyEvent k;
    if (!e.is_object() || !e.contains("key") || !e.contains("time") || !read_value(e["key"], k.key) || !read_value(e["time"], k.time))
      return false;
    out.push_back(std::move(k));
  }
  return true;
}

bool read_value(const json& v, std::vector<double>& out) {
  if (!v.is_array()) return false;
  out.assign(v.size(), 0.0);
  for (std::size_t i = 0; i < v.size(); ++i)
    if (!read_value(v[i], out[i])) return false;
  return true;
}

bool read_value(const json& v, FrameStats& out) {
  if (!v.is_object() || v.size() != 6) return false;
  const auto field = [&v](const char* key, auto& to) { return v.contains(key) && read_value(v[key], to); };
  return field("refresh_rate", out.refresh_rate) && field("mean_interval", out.mean_interval) && field("sd_interval", out.sd_interval) &&
         field("longer_than_1_5", out.longer_than_1_5) && field("longer_than_1_2", out.longer_than_1_2) &&
         field("refresh_times", out.refresh_times);
}

// Every field of `schema`'s visitor from object `j`; throws std::invalid_argument naming the
// first that is missing or of the wrong type or range.
template <class Record, class Schema>
void read_fields(const json& j, Record& r, Schema&& schema) {
  if (!j.is_object()) throw std::invalid_argument("not a JSON object");
  schema(r, [&](const char* key, auto& field) {
    const auto it = j.find(key);
    if constexpr (is_optional<std::decay_t<decltype(field)>>) {  // may be missing
      field.reset();
      if (it == j.end()) return;
      typename std::decay_t<decltype(field)>::value_type value{};
      if (!read_value(*it, value)) throw std::invalid_argument(std::string("field '") + key + "' has the wrong type or range");
      field = value;
    } else {
      if (it == j.end()) throw std::invalid_argument(std::string("missing field '") + key + "'");
      if (!read_value(*it, field)) throw std::invalid_argument(std::string("field '") + key + "' has the wrong type or range");
    }
  });
}

constexpr std::string_view kCrcKey = ",\"crc\":\"";
constexpr std::size_t kCrcSuffix = kCrcKey.size() + 8 + 2;  // ,"crc":"xxxxxxxx"}

std::uint32_t chain(std::uint32_t previous, std::string_view body) {
  const unsigned char prev[4] = {static_cast<unsigned char>(previous >> 24), static_cast<unsigned char>(previous >> 16),
                                 static_cast<unsigned char>(previous >> 8), static_cast<unsigned char>(previous)};
  uLong c = ::crc32(0L, Z_NULL, 0);
  c = ::crc32(c, prev, 4);
  c = ::crc32(c, reinterpret_cast<const Bytef*>(body.data()), static_cast<uInt>(body.size()));
  return static_cast<std::uint32_t>(c);
}

// Parses text into a record through its schema; throws std::invalid_argument.
template <class Record, class Schema>
Record parse_record(std::string_view text, Schema&& schema) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception&) {
    throw std::invalid_argument("not a JSON object");
  }
  Record r;
  read_fields(j, r, schema);
  return r;
}

}  // namespace

TrialRecord from_json_line(std::string_view line) {
  return parse_record<TrialRecord>(line, [](TrialRecord& rec, auto&& visit) { for_each_field(rec, visit); });
}

std::string crc_hex(std::uint32_t crc) {
  char buf[9];
  std::snprintf(buf, sizeof buf, "%08x", crc);
  return buf;
}

std::string seal_line(const TrialRecord& r, std::uint32_t previous, std::uint32_t& crc) {
  const std::string body = to_json_line(r);
  crc = chain(previous, body);
  return body.substr(0, body.size() - 1) + std::string(kCrcKey) + crc_hex(crc) + "\"}";
}

TrialRecord unseal_line(std::string_view line, std::uint32_t previous, std::uint32_t& crc) {
  if (line.size() < kCrcSuffix + 2 || line.substr(line.size() - kCrcSuffix, kCrcKey.size()) != kCrcKey || line.back() != '}' ||
      line[line.size() - 2] != '"')
    throw std::invalid_argument("no checksum (\"crc\" last)");
  const std::string_view hex = line.substr(line.size() - 10, 8);
  std::uint32_t stored = 0;
  const auto [end, ec] = std::from_chars(hex.data(), hex.data() + hex.size(), stored, 16);
  if (ec != std::errc() || end != hex.data() + hex.size()) throw std::invalid_argument("the checksum is not 8 hex digits");
  std::string body(line.substr(0, line.size() - kCrcSuffix));
  body += '}';
  TrialRecord r = from_json_line(body);
  if (chain(previous, body) != stored) {
    crc = stored;
    throw std::invalid_argument("the checksum does not match: the record was changed, or a record before it is missing or moved");
  }
  crc = stored;
  return r;
}

TrialLog::TrialLog(const std::filesystem::path& path, std::uint32_t last_crc, Durability durability)
    : path_(path), crc_(last_crc), durability_(durability) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_NOFOLLOW | O_CLOEXEC, 0644);
  if (fd_ < 0 && errno == ELOOP) throw std::runtime_error(link_refused(path));
  if (fd_ < 0) throw std::runtime_error(path.string() + ": cannot be opened for appending (" + std::strerror(errno) + ")");
}

TrialLog::~TrialLog() {
  if (fd_ < 0) return;
  if (durability_ == Durability::OnClose) ::fsync(fd_);  // EveryRecord: each append was
  ::close(fd_);
}

void TrialLog::close() {
  if (fd_ < 0) return;
  const int fd = std::exchange(fd_, -1);
  if (::fsync(fd) != 0) {
    const int error = errno;
    ::close(fd);
    throw std::runtime_error(path_.string() + ": fsync failed (" + std::strerror(error) + ")");
  }
  if (::close(fd) != 0) throw std::runtime_error(path_.string() + ": close failed (" + std::strerror(errno) + ")");
}

void TrialLog::append(const TrialRecord& r) {
  std::uint32_t crc = 0;
  std::string line = seal_line(r, crc_, crc);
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
  if (durability_ == Durability::EveryRecord && ::fsync(fd_) != 0)
    throw std::runtime_error(path_.string() + ": fsync failed (" + std::strerror(errno) + ")");
  crc_ = crc;
}

RecoveredLog read_log(const std::filesystem::path& path) {
  RecoveredLog out;
  std::error_code ec;
  if (!std::filesystem::exists(std::filesystem::symlink_status(path, ec))) return out;  // none yet: no trials
  std::string text;
  try {
    text = core::read_regular_file(path, {kMaxLogBytes, "a session log", false});
  } catch (const std::runtime_error& e) {  // a link, a FIFO, too large: nothing of it is used
    out.damage = e.what();
    return out;
  }
  std::size_t pos = 0;
  int line_no = 0;
  std::uint32_t previous = 0;  // the stored checksum of the line before
  while (pos < text.size()) {
    const std::size_t nl = text.find('\n', pos);
    ++line_no;
    const std::string_view line(text.data() + pos, (nl == std::string::npos ? text.size() : nl) - pos);
    const std::string where = path.string() + ":" + std::to_string(line_no) + ": ";
    if (nl == std::string::npos) {  // a write cut short: the trial will run again
      out.torn = true;
      out.warning = where + "the last record was cut short (no newline at the end) and is dropped; that trial will be run again";
      break;
    }
    std::uint32_t crc = previous;
    try {
      TrialRecord r = unseal_line(line, previous, crc);
      (out.damage.empty() ? out.trials : out.salvaged).push_back(std::move(r));
      if (out.damage.empty()) {
        out.valid_bytes = nl + 1;
        out.last_crc = crc;
      }
    } catch (const std::invalid_argument& e) {
      if (out.damage.empty()) out.damage = where + e.what();
      out.bad_lines.push_back(line_no);
    }
    previous = crc;
    pos = nl + 1;
  }
  return out;
}

void truncate_log(const std::filesystem::path& path, std::size_t valid_bytes) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_NOFOLLOW | O_CLOEXEC);
  const bool cut = fd >= 0 && ::ftruncate(fd, static_cast<off_t>(valid_bytes)) == 0;
  const int err = errno;
  if (fd >= 0) ::close(fd);
  if (!cut) throw std::runtime_error(path.string() + ": cannot be repaired (" + std::strerror(err) + ")");
}

std::string_view session_state_name(SessionState s) { return core::name_of(kStateNames, s); }
SessionState parse_session_state(std::string_view s) { return core::parse_name(kStateNames, s, "session state"); }

std::string config_hash(std::string_view config_text) { return core::hex64(core::fnv1a64(config_text)); }

bool config_hash_matches(std::string_view hash, std::string_view config_text) {
  constexpr std::uint64_t kBefore03Basis = 1469598103934665603ULL;  // see log.h
  return hash == config_hash(config_text) || hash == core::hex64(core::fnv1a64(config_text, kBefore03Basis));
}

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string manifest_text(const Manifest& m) {
  json j = json::object();
  for_each_field_of_manifest(m, [&](const char* key, const auto& field) { put(j, key, field); });
  return j.dump(2) + "\n";
}

void write_manifest(const std::filesystem::path& path, const Manifest& m) { core::write_file_atomically(path, manifest_text(m)); }

Manifest parse_manifest(std::string_view text) {
  const Manifest m = parse_record<Manifest>(text, [](Manifest& man, auto&& visit) { for_each_field_of_manifest(man, visit); });
  if (m.trials < 0) throw std::invalid_argument("field 'trials' has the wrong type or range");
  return m;
}

Manifest read_manifest(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(std::filesystem::symlink_status(path, ec))) throw std::runtime_error(path.string() + ": no manifest");
  const std::string text = core::read_regular_file(path, {kMaxManifestBytes, "a session manifest", false});
  try {
    return parse_manifest(text);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(path.string() + ": not a session manifest (" + e.what() + ")");
  }
}

std::string manifest_folder_problem(const Manifest& m, const std::filesystem::path& dir) {
  std::filesystem::path folder = std::filesystem::absolute(dir).lexically_normal();
  if (folder.filename().empty()) folder = folder.parent_path();  // "session-001/" (from "." or "..")
  const std::filesystem::path session = folder.filename(), participant = folder.parent_path().filename(),
                              study = folder.parent_path().parent_path().filename();
  for (const auto& [field, value, name] : {std::tuple{"session", &m.session, session}, std::tuple{"participant", &m.participant, participant},
                                          std::tuple{"study", &m.study, study}})
    if (*value != name.string())
      return (dir / "manifest.json").string() + ": field '" + field + "' is '" + *value + "', but the manifest sits in the folder '" +
             name.string() + "'";
  return "";
}

SessionCheck check_session(const std::filesystem::path& dir) {
  SessionCheck c;
  c.dir = dir;
  c.manifest = read_manifest(dir / "manifest.json");
  const std::filesystem::path log = dir / "trials.jsonl";
  c.log = read_log(log);
  if (!config_hash_matches(c.manifest.config_hash, c.manifest.config)) {
    c.problem = (dir / "manifest.json").string() + ": config_hash " + c.manifest.config_hash + " is not the hash of its config text";
    return c;
  }
  c.problem = manifest_folder_problem(c.manifest, dir);
  if (!c.problem.empty()) return c;
  if (!c.log.damage.empty()) {
    c.problem = c.log.damage;
    return c;
  }
  if (c.manifest.state == SessionState::Running) return c;  // still being written, or killed: resume carries on
  const int n = static_cast<int>(c.log.trials.size());
  if (c.log.torn || c.manifest.trials != n)
    c.problem = log.string() + ":" + std::to_string(n + 1) + ": the manifest counts " + std::to_string(c.manifest.trials) +
                " trials of this " + name_of(c.manifest.state) + " session, the log holds " + std::to_string(n) + " that verify" +
                (c.log.torn ? " and a torn line" : "");
  else if (c.manifest.log_crc != crc_hex(c.log.last_crc))
    c.problem = log.string() + ":" + std::to_string(n) + ": the last checksum is " + crc_hex(c.log.last_crc) + ", the manifest says " +
                c.manifest.log_crc;
  return c;
}

namespace {

// Who holds a session, from its `lock` note ("unknown" when there is none yet, or it is gone).
std::string session_holder(const std::filesystem::path& note) {
  std::string holder;
  try {
    holder = core::read_regular_file(note, {64, "a session's lock", false});
  } catch (const std::runtime_error&) {
    // the holder has not said who it is yet, or its note is gone: it still holds the folder
  }
  holder = holder.substr(0, holder.find('\n'));
  return holder.empty() ? "unknown" : holder;
}

// Writes this process's pid into the `lock` note, never through a link; "" or why it failed.
// `locked_note`: the note's own descriptor when it is what holds the lock (it is written through
// that one: closing another descriptor of the file would drop an emulated lock).
std::string write_holder(const std::filesystem::path& note, int locked_note) {
  const int fd = locked_note >= 0 ? locked_note : ::open(note.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_NOFOLLOW | O_CLOEXEC, 0644);
  if (fd < 0 && errno == ELOOP) return link_refused(note);
  if (fd < 0) return note.string() + ": cannot be written (" + std::strerror(errno) + ")";
  const std::string pid = std::to_string(::getpid()) + "\n";
  const ssize_t n = locked_note >= 0 && ::ftruncate(fd, 0) != 0 ? -1 : ::pwrite(fd, pid.data(), pid.size(), 0);
  const int err = errno;
  if (fd != locked_note) ::close(fd);
  if (n == static_cast<ssize_t>(pid.size())) return "";
  return note.string() + ": cannot be written (" + (n < 0 ? std::strerror(err) : "short write") + ")";
}

}  // namespace

SessionLock::SessionLock(const std::filesystem::path& dir) {
  // The lock is on the session folder itself: no file a user could delete lets a second writer
  // in. Where the file system cannot lock a folder (NFS emulates flock with byte-range locks,
  // which need a file open for writing), the `lock` file is locked instead.
  fd_ = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
  if (fd_ < 0) throw std::runtime_error(dir.string() + ": cannot be opened as a session folder (" + std::strerror(errno) + ")");
  const std::filesystem::path note = dir / "lock";
  int locked = ::flock(fd_, LOCK_EX | LOCK_NB), err = errno;
  bool on_note = false;
  if (locked != 0 && (err == EBADF || err == ENOLCK || err == EINVAL)) {
    on_note = true;
    ::close(fd_);
    fd_ = ::open(note.c_str(), O_RDWR | O_CREAT | O_NOFOLLOW | O_CLOEXEC, 0644);
    if (fd_ < 0) {
      err = errno;
      throw std::runtime_error(err == ELOOP ? link_refused(note) : note.string() + ": cannot be opened (" + std::strerror(err) + ")");
    }
    locked = ::flock(fd_, LOCK_EX | LOCK_NB);
    err = errno;
  }
  if (locked != 0) {
    ::close(fd_);
    fd_ = -1;
    if (err != EWOULDBLOCK) throw std::runtime_error(dir.string() + ": cannot be locked (" + std::strerror(err) + ")");
    throw std::runtime_error(dir.string() + ": the session is in use by process " + session_holder(note) +
                             "; wait for it to finish, or stop it first");
  }
  // The folder is ours (a lock left by a killed process went with it): say who holds it.
  if (const std::string problem = write_holder(note, on_note ? fd_ : -1); !problem.empty()) {
    ::close(fd_);
    fd_ = -1;
    throw std::runtime_error(problem);
  }
}

SessionLock::~SessionLock() {
  if (fd_ >= 0) ::close(fd_);  // closing releases the lock
}

unsigned long long session_number(const std::filesystem::path& dir) {
  const std::string name = dir.filename().string();
  if (name.rfind("session-", 0) != 0) return ~0ULL;
  unsigned long long n = 0;
  const char* first = name.data() + 8;
  const char* last = name.data() + name.size();
  const auto [end, ec] = std::from_chars(first, last, n);
  return ec == std::errc() && end == last && first != last ? n : ~0ULL;
}

std::string session_name(unsigned long long number) {
  char name[32];
  std::snprintf(name, sizeof name, "session-%03llu", number);
  return name;
}

std::string link_refused(const std::filesystem::path& file) {
  return file.string() + ": is a symbolic link; a session folder's files must be its own (nothing was changed)";
}

std::string_view id_rule() { return "letters, digits, '-' and '_' (1-64, the first a letter or digit)"; }

bool valid_participant_id(std::string_view id) {
  if (id.empty() || id.size() > 64) return false;
  if (!std::isalnum(static_cast<unsigned char>(id.front()))) return false;  // never an option ("--help")
  for (char c : id)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_')) return false;
  return true;
}

unsigned long long next_session_number(const std::filesystem::path& out, const std::string& study, const std::string& participant) {
  unsigned long long next = 1;
  for (const std::filesystem::path& dir : sessions(out, study, participant))
    if (session_number(dir) != ~0ULL) next = std::max(next, session_number(dir) + 1);
  return next;
}

std::filesystem::path create_session(const std::filesystem::path& out, const std::string& study, const std::string& participant,
                                     unsigned long long number) {
  if (!valid_participant_id(participant))
    throw std::invalid_argument("participant id '" + participant + "' may hold only " + std::string(id_rule()));
  if (!valid_participant_id(study)) throw std::invalid_argument("study name '" + study + "' may hold only " + std::string(id_rule()));
  if (number < 1 || number > 99999) throw std::invalid_argument("session number " + std::to_string(number) + ": must lie in [1, 99999]");
  const std::filesystem::path base = out / study / participant;
  std::error_code ec;
  std::filesystem::create_directories(base, ec);
  if (ec) throw std::runtime_error(base.string() + ": cannot create (" + ec.message() + ")");
  const std::filesystem::path dir = base / session_name(number);
  if (::mkdir(dir.c_str(), 0755) == 0) return dir;  // atomic: of two starts at once, one makes it
  if (errno == EEXIST)
    throw std::runtime_error(dir.string() + ": already exists (another start of participant " + participant +
                             " made it at the same moment?); nothing was written");
  throw std::runtime_error(dir.string() + ": cannot create (" + std::strerror(errno) + ")");
}

std::vector<std::filesystem::path> sessions(const std::filesystem::path& out, const std::string& study,
                                            const std::string& participant) {
  const std::filesystem::path base = out / study / participant;
  std::vector<std::filesystem::path> found;
  std::error_code ec;
  if (!std::filesystem::is_directory(base, ec)) return found;
  for (const auto& e : std::filesystem::directory_iterator(base, ec))
    if (e.is_directory() && e.path().filename().string().rfind("session-", 0) == 0) found.push_back(e.path());
  // By number, not by name: session-1000 comes after session-999.
  const auto key = [](const std::filesystem::path& p) { return std::pair{session_number(p), p.filename().string()}; };
  std::sort(found.begin(), found.end(), [&](const auto& a, const auto& b) { return key(a) < key(b); });
  return found;
}

std::optional<std::filesystem::path> latest_session(const std::filesystem::path& out, const std::string& study,
                                                    const std::string& participant) {
  const std::vector<std::filesystem::path> all = sessions(out, study, participant);
  if (all.empty()) return std::nullopt;
  return all.back();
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
