// The session folder and its files: manifest.json and the append-only trials.jsonl, written so
// that a killed process loses at most the trial in progress, and read back after a crash.
//
//   OUT/<study>/<participant>/<session>/manifest.json
//   OUT/<study>/<participant>/<session>/trials.jsonl   one JSON object per line, fsync'd
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace ballistic::logging {

// One trial as logged. Levels are in their own unit (m/s or m/s^2); the error spec is what the
// stimulus generator was given.
struct TrialRecord {
  int index = 0;             // 0, 1, 2 ... in presentation order, put-back trials included
  int block = 0;
  std::string condition;
  int staircase = -1;        // index into the session's staircases; -1 for catch and training
  double level = 0;
  std::string level_unit;    // "m/s" or "m/s^2"
  std::string error;         // none, horizontal, vertical, gravity, composite
  double error_horizontal = 0, error_vertical = 0, error_gravity = 0;
  std::string source;        // source motion name
  std::string kind = "test"; // test, catch, training
  int interval_with_error = 0;  // 2AFC: 1 or 2; 0 for yes/no
  bool put_back = false;     // not used by any staircase (e.g. dropped frames): shown again later
  std::string response;      // the key meaning: "error", "no error", "1", "2"
  bool positive = false;     // correct (2AFC) or "error" (yes/no)
  int rating = -1;           // 0-9, -1 without ratings
  double reaction_time = 0;  // s from stimulus offset
  int dropped_frames = 0;
  double started = 0, ended = 0;  // s since the session began
};

std::string to_json_line(const TrialRecord& r);  // no newline
// Throws std::invalid_argument naming the field for a line that is not a trial record.
TrialRecord from_json_line(std::string_view line);

// Appends records, each written and fsync'd before append() returns.
class TrialLog {
 public:
  explicit TrialLog(const std::filesystem::path& path);  // creates or opens for appending
  ~TrialLog();
  TrialLog(const TrialLog&) = delete;
  TrialLog& operator=(const TrialLog&) = delete;
  void append(const TrialRecord& r);  // throws std::runtime_error if the disk refuses

 private:
  int fd_ = -1;
  std::filesystem::path path_;
};

struct RecoveredLog {
  std::vector<TrialRecord> trials;
  bool torn = false;          // the last line was cut short and dropped
  std::size_t valid_bytes = 0;
  std::string warning;        // what was dropped, for the user
};

// Reads a log; a last line without its newline or not parseable is torn and dropped. A bad line
// anywhere else throws std::runtime_error naming the file and line. Missing file: no trials.
RecoveredLog read_log(const std::filesystem::path& path);
// Cuts the file back to its valid records (after read_log found a torn tail).
void truncate_log(const std::filesystem::path& path, std::size_t valid_bytes);

struct Manifest {
  std::string study, participant, session;
  std::string config;          // the config file's text
  std::string config_hash;     // FNV-1a 64 of it, hex
  std::uint64_t seed = 0;
  std::string program_version, git_commit;
  std::string mode;            // "simulate" or "run"
  std::string display;         // e.g. "1280x720 @ 60 Hz", or "none"
  std::string started, ended;  // ISO 8601, UTC
  std::string state = "running";  // running, complete, aborted
  int trials = 0;
};

void write_manifest(const std::filesystem::path& path, const Manifest& m);  // atomic
Manifest read_manifest(const std::filesystem::path& path);                // throws std::runtime_error

std::string fnv1a_hex(std::string_view text);
std::string utc_now();  // ISO 8601

// Letters, digits, '-' and '_' only, 1 to 64 of them: never a path.
bool valid_participant_id(std::string_view id);

// The next session folder for a participant ("session-001", "session-002", ...), created empty;
// an existing one is never reused. Throws std::invalid_argument for a bad id.
std::filesystem::path create_session(const std::filesystem::path& out, const std::string& study, const std::string& participant);
// The newest session folder, if any.
std::optional<std::filesystem::path> latest_session(const std::filesystem::path& out, const std::string& study,
                                                    const std::string& participant);

// One tidy CSV row per trial, with a header, for R and pandas.
struct CsvRow {
  std::string study, participant, session;
  TrialRecord trial;
};
void write_trials_csv(const std::filesystem::path& path, const std::vector<CsvRow>& rows);

}  // namespace ballistic::logging
