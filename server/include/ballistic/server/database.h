// The study server's database behind one small interface, so that one schema and one set of
// statements serve both: SQLite (a file, the embedded default) and PostgreSQL (a URL, for
// several server processes at once). Statements take $1, $2, ... parameters, bound as text;
// rows come back as text (NULL as an empty string).
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace ballistic::server {

class DatabaseError : public std::runtime_error {
 public:
  DatabaseError(const std::string& what, bool unique_violation = false) : std::runtime_error(what), unique_violation_(unique_violation) {}
  // The statement would have stored a second row with the same key.
  bool unique_violation() const { return unique_violation_; }

 private:
  bool unique_violation_;
};

using Rows = std::vector<std::vector<std::string>>;

// One connection; not for two threads at once. Every call throws DatabaseError saying what the
// database said.
class Database {
 public:
  virtual ~Database() = default;
  // The rows a statement returns.
  virtual Rows query(const std::string& sql, const std::vector<std::string>& params = {}) = 0;
  // Runs a statement; returns how many rows it changed.
  virtual long long execute(const std::string& sql, const std::vector<std::string>& params = {}) = 0;
  // A write transaction (SQLite takes its write lock at once), its commit (durable when it
  // returns: SQLite with synchronous=FULL, PostgreSQL with synchronous_commit on, set by the
  // connection), and a rollback that never throws.
  virtual void begin() = 0;
  virtual void commit() = 0;
  virtual void rollback() noexcept = 0;
  // False once the connection is lost (PostgreSQL restarted): the pool opens another.
  virtual bool healthy() const = 0;
};

// "postgresql://..." or "postgres://..." opens PostgreSQL (libpq's URL form); anything else is a
// SQLite file, created if missing ("sqlite:" in front is allowed), in WAL mode with synchronous
// commits. Throws DatabaseError naming the database.
std::unique_ptr<Database> connect_database(const std::string& url);
bool is_postgres_url(const std::string& url);
// The file of a SQLite URL ("sqlite:PATH" or PATH), as connect_database opens it.
std::string sqlite_path(const std::string& url);

}  // namespace ballistic::server
