// The session folder and its files: manifest.json and the append-only trials.jsonl, written so
// that a killed process loses at most the trial in progress, and read back after a crash.
//
//   OUT/<study>/<participant>/<session>/manifest.json
//   OUT/<study>/<participant>/<session>/trials.jsonl   one JSON object per line, fsync'd
//   OUT/<study>/<participant>/<session>/lock           the pid of the process writing it
//
// Every log line ends with a checksum that chains it to the line before, and the manifest of a
// finished session holds the trial count and the last checksum: a changed, missing, reordered or
// cut record is found, and named by file and line.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "ballistic/core/trial.h"

namespace ballistic::logging {

// A key pressed while a stimulus was on the screen (an anticipation): its name ("E", "KP_3",
// "Escape") and when, in s from the stimulus onset.
struct KeyEvent {
  std::string key;
  double time = 0;
  bool operator==(const KeyEvent&) const = default;
};

// How a display's refreshes went while a stimulus was on, as a browser's animation frames tell
// (the page's participants): s and Hz.
struct FrameStats {
  double refresh_rate = 0;                       // Hz, measured before the first trial
  double mean_interval = 0, sd_interval = 0;     // s, of the intervals between refreshes
  int longer_than_1_5 = 0, longer_than_1_2 = 0;  // intervals longer than 1.5 (a refresh missed) and 1.2 (PsychoPy's rule) refreshes
  std::vector<double> refresh_times;             // s, every refresh from the first
  bool operator==(const FrameStats&) const = default;
};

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
  core::TrialKind kind = core::TrialKind::Test;  // "test", "catch", "training" in the JSON
  int interval_with_error = 0;  // 2AFC: 1 or 2; 0 for yes/no
  bool put_back = false;     // not used by any staircase (e.g. dropped frames): shown again later
  std::string response;      // the key meaning: "error", "no error", "1", "2"
  bool positive = false;     // correct (2AFC) or "error" (yes/no)
  int rating = -1;           // 0-9, -1 without ratings
  double reaction_time = 0;  // s from stimulus offset
  int dropped_frames = 0;
  double started = 0, ended = 0;  // s since the session began
  // How the motion was drawn: "human" or "sphere". Unset in logs written before it was recorded,
  // whose every trial was drawn as its condition says (catch trials as the character).
  std::optional<core::Render> render;
  // A person's trials (unset in simulated ones and in older logs): the keys pressed
  // during the stimulus, whether the answer came faster than the study's min_rt, and how many
  // times the stimulus was shown again after a pause before it was answered.
  std::optional<std::vector<KeyEvent>> anticipations;
  std::optional<bool> fast;
  std::optional<int> reshown;
  // 2AFC with different sources: the source shown in the interval without the error.
  std::optional<std::string> other_source;
  // Gravity errors: the shown flight's effective gravity by the metric's eq. 2 (m/s^2), beside
  // the constant asked for (error_gravity); they differ where the seam is closed in the flight.
  std::optional<double> achieved_gravity;
  // A browser's trials: the stimulus' refreshes (dropped_frames holds its late content frames).
  std::optional<FrameStats> frames;
};

std::string to_json_line(const TrialRecord& r);  // no newline, no checksum
// Throws std::invalid_argument naming the field for a line that is not a trial record (missing
// fields, wrong types, integers out of range).
TrialRecord from_json_line(std::string_view line);

// A log line: the record's JSON with a last field "crc", the CRC-32 (zlib's) of the previous
// line's checksum (4 bytes, big-endian; 0 before the first line) and the JSON without it.
// `crc` receives this line's checksum.
std::string seal_line(const TrialRecord& r, std::uint32_t previous, std::uint32_t& crc);
// The record of a sealed line whose predecessor's checksum is `previous`; `crc` receives the
// line's stored checksum (also when it does not match). Throws std::invalid_argument saying
// what is wrong.
TrialRecord unseal_line(std::string_view line, std::uint32_t previous, std::uint32_t& crc);
std::string crc_hex(std::uint32_t crc);  // 8 lower-case hex digits

// When a log's records reach the disk.
enum class Durability {
  EveryRecord,  // fsync'd before append() returns: a power cut loses no answered trial (people)
  OnClose,      // written at once (a crash or kill of the program loses nothing), fsync'd by
                // close(): a power cut may lose the tail, which the next resume runs again
};

// Appends sealed records.
class TrialLog {
 public:
  // Creates or opens for appending; `last_crc` is the checksum of the log's last line (0: empty).
  explicit TrialLog(const std::filesystem::path& path, std::uint32_t last_crc = 0,
                    Durability durability = Durability::EveryRecord);
  ~TrialLog();  // closes; a close() that was not called is made without its fsync's error
  TrialLog(const TrialLog&) = delete;
  TrialLog& operator=(const TrialLog&) = delete;
  void append(const TrialRecord& r);  // throws std::runtime_error if the disk refuses
  void close();                       // fsyncs and closes; throws std::runtime_error if the disk refuses
  std::uint32_t last_crc() const { return crc_; }

 private:
  int fd_ = -1;
  std::filesystem::path path_;
  std::uint32_t crc_ = 0;
  Durability durability_;
};

struct RecoveredLog {
  std::vector<TrialRecord> trials;  // the records up to the first that does not verify
  bool torn = false;                // the last line was cut short (no newline) and dropped
  std::size_t valid_bytes = 0;      // bytes of `trials`
  std::uint32_t last_crc = 0;       // checksum of the last of `trials` (0: none)
  std::string warning;              // the torn line, for the user
  std::string damage;               // "FILE:LINE: what is wrong" of the first line that does not verify; empty: none
  std::vector<TrialRecord> salvaged;  // records after that line that verify against the line before them
  std::vector<int> bad_lines;         // every line that does not verify
};

// The largest session log and manifest read (a session of 100000 trials logs about 100 MiB; a
// manifest holds its config, at most 1 MiB).
constexpr std::size_t kMaxLogBytes = std::size_t{256} << 20, kMaxManifestBytes = std::size_t{4} << 20;

// Reads and verifies a log. Missing file: no trials. Never throws for what the file holds; a
// log that is a symbolic link, not a regular file or larger than kMaxLogBytes is `damage`.
// The session's files are never read or written through a symbolic link.
RecoveredLog read_log(const std::filesystem::path& path);
// Cuts the file back to its valid records (after read_log found a torn tail or damage); never
// through a symbolic link.
void truncate_log(const std::filesystem::path& path, std::size_t valid_bytes);

// A session as its manifest says: still being written (or killed), finished, or stopped by the
// participant.
enum class SessionState { Running, Complete, Aborted };
std::string_view session_state_name(SessionState s);   // "running", "complete", "aborted"
SessionState parse_session_state(std::string_view s);  // throws std::invalid_argument

struct Manifest {
  std::string study, participant, session;
  std::string config;          // the config file's text
  std::string config_hash;     // config_hash(config): FNV-1a 64 of it, hex
  std::uint64_t seed = 0;
  std::string program_version, git_commit;
  std::string mode;            // "simulate" or "run"
  std::string display;         // e.g. "1280x720 @ 60 Hz", or "none"
  std::string started, ended;  // ISO 8601, UTC
  SessionState state = SessionState::Running;
  int trials = 0;                 // complete or aborted: the log's records
  std::string log_crc;            // complete or aborted: the log's last checksum (crc_hex)
  std::vector<std::string> repairs;  // what a forced resume cut from a damaged log, and why
  // What seeds the participant's random streams (trial order, jumps, intervals), with `seed`:
  // drawn from the participant id, so that two ids see different sequences and one id the same.
  // Absent in manifests written before 0.2, whose streams follow the participant's index.
  std::optional<std::uint64_t> participant_stream;
  // Complete or aborted: trials put back for late frames, and trials that counted although late.
  // Absent in manifests written before 0.2.
  std::optional<int> put_backs, shown_late;
  // How answers were taken: "yesno", "rating", "yesno+confidence" or "2afc". Absent in older manifests.
  std::optional<std::string> response_scheme;
  // Each source motion as shown, by name: 16 hex digits of its hash (stimulus::motion_hash), so a
  // resume can refuse a source changed since the session began. Absent in older manifests.
  std::optional<std::map<std::string, std::string>> source_hashes;
};

std::string manifest_text(const Manifest& m);                              // the JSON a manifest file holds
void write_manifest(const std::filesystem::path& path, const Manifest& m);  // manifest_text, written atomically
Manifest read_manifest(const std::filesystem::path& path);                // throws std::runtime_error
// Throws std::invalid_argument naming the field for text that is not a manifest.
Manifest parse_manifest(std::string_view text);

// A session's files checked against each other and against their folder: the manifest's config
// text against its hash, its study, participant and session against the folders it sits in
// (STUDY/PARTICIPANT/SESSION), the log's chain, and for a finished session the manifest's count
// and last checksum.
struct SessionCheck {
  std::filesystem::path dir;
  Manifest manifest;
  RecoveredLog log;
  std::string problem;  // "FILE:LINE: what is wrong"; empty when the session verifies
  bool manifest_read = true;  // false: the manifest is missing or unreadable (`problem` says which)
  bool ok() const { return problem.empty(); }
};
// Throws std::runtime_error for a missing or unreadable manifest.
SessionCheck check_session(const std::filesystem::path& dir);
// Where manifest `m`'s study, participant or session disagrees with the folders of `dir`, the
// session folder it sits in (STUDY/PARTICIPANT/SESSION): "DIR/manifest.json: field 'study' is
// 'X', but the manifest sits in the folder 'Y'"; empty when they agree.
std::string manifest_folder_problem(const Manifest& m, const std::filesystem::path& dir);

// One writer per session: an advisory lock (flock) on the session folder itself for the object's
// lifetime, so that deleting a file cannot let a second writer in; DIR/lock names the holder's
// pid. A second process is refused with std::runtime_error naming it; a lock left by a killed
// process is free (the kernel dropped it with the process). A `lock` that is a symbolic link is
// refused and never written through.
class SessionLock {
 public:
  explicit SessionLock(const std::filesystem::path& dir);
  ~SessionLock();
  SessionLock(const SessionLock&) = delete;
  SessionLock& operator=(const SessionLock&) = delete;

 private:
  int fd_ = -1;  // the session folder, locked
};

// What a manifest's config_hash holds: FNV-1a 64 of the config text (core::fnv1a64), 16 hex digits.
std::string config_hash(std::string_view config_text);
// Whether `hash` is config_hash(config_text), or the hash manifests before 0.3 wrote: FNV-1a
// with an offset basis one digit short (1469598103934665603), which they still verify with.
bool config_hash_matches(std::string_view hash, std::string_view config_text);
std::string utc_now();  // ISO 8601

// Letters, digits, '-' and '_' only, 1 to 64 of them, the first a letter or digit: never a path
// and never an option ("--help").
bool valid_participant_id(std::string_view id);
// The one-line refusal of a session file that is a symbolic link: "FILE: is a symbolic link; ...".
std::string link_refused(const std::filesystem::path& file);
// That rule in words, for messages: "letters, digits, '-' and '_' (1-64, the first a letter or digit)".
std::string_view id_rule();

// The folder OUT/STUDY/PARTICIPANT/session-NNN (number 1 to 99999), created empty and
// exclusively: of two starts that want one number, one gets it and the other a
// std::runtime_error that says so. Throws std::invalid_argument for a bad id or number.
std::filesystem::path create_session(const std::filesystem::path& out, const std::string& study, const std::string& participant,
                                     unsigned long long number);
// One past the participant's newest session number (1: none yet).
unsigned long long next_session_number(const std::filesystem::path& out, const std::string& study, const std::string& participant);
// "session-001", ..., "session-999", "session-1000".
std::string session_name(unsigned long long number);
// N of a folder named session-N (~0: another name).
unsigned long long session_number(const std::filesystem::path& dir);
// A participant's session folders, oldest first, by number (session-999 before session-1000; none: empty).
std::vector<std::filesystem::path> sessions(const std::filesystem::path& out, const std::string& study,
                                            const std::string& participant);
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
