#include "ballistic/server/store.h"

#include <string>

namespace ballistic::server {
namespace {

// Version 1. The same statements create it in SQLite and in PostgreSQL.
const char* const kSchema[] = {
    "CREATE TABLE IF NOT EXISTS sessions (study TEXT NOT NULL, participant TEXT NOT NULL, session TEXT NOT NULL, "
    "secret TEXT NOT NULL, state TEXT NOT NULL, trials INTEGER NOT NULL, last_crc BIGINT NOT NULL, manifest TEXT NOT NULL, "
    "PRIMARY KEY (study, participant))",
    "CREATE TABLE IF NOT EXISTS trials (study TEXT NOT NULL, participant TEXT NOT NULL, idx INTEGER NOT NULL, line TEXT NOT NULL, "
    "PRIMARY KEY (study, participant, idx))",
};

SessionRow session_of(const std::vector<std::string>& r) {
  SessionRow s;
  s.study = r[0];
  s.participant = r[1];
  s.session = r[2];
  s.secret = r[3];
  s.state = r[4];
  s.trials = std::stoi(r[5]);
  s.last_crc = static_cast<std::uint32_t>(std::stoll(r[6]));
  s.manifest = r[7];
  return s;
}

// The version a schema_version table holds (0: none yet).
int version_of(const Rows& rows) { return rows.empty() ? 0 : std::stoi(rows[0][0]); }

const char* const kSessionColumns = "SELECT study, participant, session, secret, state, trials, last_crc, manifest FROM sessions";

}  // namespace

ConnectionPool::ConnectionPool(std::string url, int connections) : url_(std::move(url)), capacity_(std::max(1, connections)) {}

ConnectionPool::Lease::~Lease() {
  std::lock_guard<std::mutex> lock(pool_.mutex_);
  if (db_ && db_->healthy()) pool_.idle_.push_back(std::move(db_));
  else --pool_.opened_;
  pool_.returned_.notify_one();
}

ConnectionPool::Lease ConnectionPool::lease() {
  std::unique_lock<std::mutex> lock(mutex_);
  returned_.wait(lock, [&] { return !idle_.empty() || opened_ < capacity_; });
  if (!idle_.empty()) {
    std::unique_ptr<Database> db = std::move(idle_.back());
    idle_.pop_back();
    return Lease(*this, std::move(db));
  }
  ++opened_;
  lock.unlock();
  try {
    return Lease(*this, connect_database(url_));
  } catch (...) {
    std::lock_guard<std::mutex> relock(mutex_);
    --opened_;
    returned_.notify_one();
    throw;
  }
}

StudyStore::StudyStore(const std::string& url, int connections, Schema schema) : pool_(url, connections) {
  if (schema == Schema::Migrate) migrate();
  else check_schema();
}

void StudyStore::check_schema() {
  auto db = pool_.lease();
  Rows v;
  try {
    v = db->query("SELECT version FROM schema_version");
  } catch (const DatabaseError&) {
    throw DatabaseError(pool_.url() + ": not a study server's database (it has no schema_version table)");
  }
  const int version = version_of(v);
  if (version != kSchemaVersion)
    throw DatabaseError(pool_.url() + ": the database's schema is version " + std::to_string(version) + ", this program reads " +
                        std::to_string(kSchemaVersion) + (version > kSchemaVersion ? "; use a newer ballistic" : "; serve migrates it"));
}

void StudyStore::migrate() {
  auto db = pool_.lease();
  db->begin();
  try {
    // Two servers started at once on a new PostgreSQL database: one creates the schema, the
    // other waits for it (SQLite's BEGIN IMMEDIATE already serialises them).
    if (is_postgres_url(pool_.url())) db->query("SELECT pg_advisory_xact_lock(7208413)");
    db->execute("CREATE TABLE IF NOT EXISTS schema_version (version INTEGER NOT NULL)");
    const Rows v = db->query("SELECT version FROM schema_version");
    const int version = version_of(v);
    if (version > kSchemaVersion)
      throw DatabaseError(pool_.url() + ": the database's schema is version " + std::to_string(version) + ", newer than this program's (" +
                          std::to_string(kSchemaVersion) + "); use a newer ballistic");
    if (version < 1) {
      for (const char* sql : kSchema) db->execute(sql);
      db->execute(v.empty() ? "INSERT INTO schema_version (version) VALUES ($1)" : "UPDATE schema_version SET version = $1",
                  {std::to_string(kSchemaVersion)});
    }
    db->commit();
  } catch (...) {
    db->rollback();
    throw;
  }
}

std::optional<SessionRow> StudyStore::session(const std::string& study, const std::string& participant) {
  auto db = pool_.lease();
  const Rows r = db->query(std::string(kSessionColumns) + " WHERE study = $1 AND participant = $2", {study, participant});
  if (r.empty()) return std::nullopt;
  return session_of(r[0]);
}

std::vector<SessionRow> StudyStore::sessions(const std::string& study) {
  auto db = pool_.lease();
  const Rows r = study.empty() ? db->query(std::string(kSessionColumns) + " ORDER BY study, participant")
                               : db->query(std::string(kSessionColumns) + " WHERE study = $1 ORDER BY participant", {study});
  std::vector<SessionRow> out;
  for (const auto& row : r) out.push_back(session_of(row));
  return out;
}

bool StudyStore::create_session(const SessionRow& s) {
  auto db = pool_.lease();
  try {
    db->execute("INSERT INTO sessions (study, participant, session, secret, state, trials, last_crc, manifest) "
                "VALUES ($1, $2, $3, $4, $5, $6, $7, $8)",
                {s.study, s.participant, s.session, s.secret, s.state, std::to_string(s.trials), std::to_string(s.last_crc), s.manifest});
    return true;
  } catch (const DatabaseError& e) {
    if (e.unique_violation()) return false;
    throw;
  }
}

std::vector<std::string> StudyStore::trial_lines(const std::string& study, const std::string& participant) {
  auto db = pool_.lease();
  std::vector<std::string> lines;
  for (auto& row : db->query("SELECT line FROM trials WHERE study = $1 AND participant = $2 ORDER BY idx", {study, participant}))
    lines.push_back(std::move(row[0]));
  return lines;
}

bool StudyStore::append_trial(const std::string& study, const std::string& participant, int index, const std::string& line,
                              std::uint32_t crc, const SessionEnd* end) {
  auto db = pool_.lease();
  db->begin();
  try {
    // The row's lock (taken by the update) orders two processes storing the same trial: the
    // second finds the count moved and changes nothing.
    const long long claimed =
        end ? db->execute("UPDATE sessions SET trials = $1, last_crc = $2, state = $3, manifest = $4 WHERE study = $5 AND "
                          "participant = $6 AND trials = $7 AND state = 'running'",
                          {std::to_string(index + 1), std::to_string(crc), end->state, end->manifest, study, participant, std::to_string(index)})
            : db->execute("UPDATE sessions SET trials = $1, last_crc = $2 WHERE study = $3 AND participant = $4 AND trials = $5 AND "
                          "state = 'running'",
                          {std::to_string(index + 1), std::to_string(crc), study, participant, std::to_string(index)});
    if (claimed != 1) {
      db->rollback();
      return false;
    }
    db->execute("INSERT INTO trials (study, participant, idx, line) VALUES ($1, $2, $3, $4)", {study, participant, std::to_string(index), line});
    db->commit();
    return true;
  } catch (...) {
    db->rollback();
    throw;
  }
}

long long StudyStore::trial_count(const std::string& study) {
  auto db = pool_.lease();
  const Rows r = db->query("SELECT COUNT(*) FROM trials WHERE study = $1", {study});
  return r.empty() ? 0 : std::stoll(r[0][0]);
}

}  // namespace ballistic::server
