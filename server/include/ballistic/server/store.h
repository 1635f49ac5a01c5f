// A study's sessions in the database: one row per participant's session (its secret, state,
// trial count, last checksum and manifest) and one row per trial (its sealed log line, exactly
// as trials.jsonl holds it). The database is the one source of truth: any number of server
// processes may share it, and a trial is stored only if the session holds exactly the trials
// before it, in one transaction, so no answer is lost or stored twice.
//
//   StudyStore store("study.sqlite");                    // or postgresql://...
//   store.create_session({...});                         // false: the participant has one
//   store.append_trial("study-1", "p01", 0, line, crc, nullptr);  // false: another process was first
#pragma once

#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "ballistic/server/database.h"

namespace ballistic::server {

// The schema this program writes; a database of a newer one is refused.
inline constexpr int kSchemaVersion = 1;

struct SessionRow {
  std::string study, participant;
  std::string session = "session-001";  // its folder's name in an export
  std::string secret;                   // authorises the session's requests
  std::string state = "running";        // logging::session_state_name
  int trials = 0;
  std::uint32_t last_crc = 0;           // checksum of its last trial's line (0: none)
  std::string manifest;                 // logging::manifest_text, as begun or as finished
  bool operator==(const SessionRow&) const = default;
};

// How a session ended: its state ("complete", or "aborted" when cut short) and final manifest.
struct SessionEnd {
  std::string state;
  std::string manifest;
};

// Up to `connections` connections, opened as they are wanted, each used by one thread at a time.
class ConnectionPool {
 public:
  ConnectionPool(std::string url, int connections);
  // A connection of the pool for the lease's lifetime (a lost one is replaced).
  class Lease {
   public:
    Lease(ConnectionPool& pool, std::unique_ptr<Database> db) : pool_(pool), db_(std::move(db)) {}
    ~Lease();
    Lease(const Lease&) = delete;
    Lease& operator=(const Lease&) = delete;
    Database& operator*() { return *db_; }
    Database* operator->() { return db_.get(); }

   private:
    ConnectionPool& pool_;
    std::unique_ptr<Database> db_;
  };
  Lease lease();
  const std::string& url() const { return url_; }

 private:
  std::string url_;
  int capacity_, opened_ = 0;
  std::mutex mutex_;
  std::condition_variable returned_;
  std::vector<std::unique_ptr<Database>> idle_;
};

class StudyStore {
 public:
  enum class Schema {
    Migrate,    // create the tables, or bring them to kSchemaVersion (serve)
    MustExist,  // read a database as it is, changing nothing (export)
  };
  // Connects and creates or migrates the schema (a version table), or checks it. Throws
  // DatabaseError, also for a database of a newer schema (or with MustExist, of another one or none).
  StudyStore(const std::string& url, int connections = 8, Schema schema = Schema::Migrate);

  std::optional<SessionRow> session(const std::string& study, const std::string& participant);
  // Every session of `study` (all studies: empty), by study and participant.
  std::vector<SessionRow> sessions(const std::string& study = "");
  // False when the participant already has a session (another process may have made it just now).
  bool create_session(const SessionRow& row);
  // The session's trial lines, index 0 first.
  std::vector<std::string> trial_lines(const std::string& study, const std::string& participant);
  // Stores trial `index` (its sealed line and checksum) if the session is running and holds
  // exactly `index` trials; with `end` the session ends with it. One transaction, committed
  // before it returns. False: the session holds another count or has ended (another process
  // stored it first); nothing was changed.
  bool append_trial(const std::string& study, const std::string& participant, int index, const std::string& line,
                    std::uint32_t crc, const SessionEnd* end);
  // Trials stored across the study's sessions.
  long long trial_count(const std::string& study);
  const std::string& url() const { return pool_.url(); }

 private:
  void migrate();
  void check_schema();
  ConnectionPool pool_;
};

}  // namespace ballistic::server
