// SQLite behind Database: WAL, synchronous=FULL (a commit is on disk when it returns), a busy
// timeout so that two writers wait for each other instead of failing, prepared statements kept.
#include <sqlite3.h>

#include <map>
#include <string>

#include "database_impl.h"

namespace ballistic::server {
namespace {

class SqliteDatabase : public Database {
 public:
  explicit SqliteDatabase(const std::string& path) : path_(path) {
    if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX, nullptr) != SQLITE_OK) {
      const std::string why = db_ ? sqlite3_errmsg(db_) : "out of memory";
      sqlite3_close(db_);
      throw DatabaseError(path + ": cannot open the database (" + why + ")");
    }
    sqlite3_busy_timeout(db_, 30000);
    try {
      query("PRAGMA journal_mode=WAL", {});  // fails for a file that is not a database
      execute("PRAGMA synchronous=FULL", {});
    } catch (...) {
      close();
      throw;
    }
  }
  ~SqliteDatabase() override { close(); }

  Rows query(const std::string& sql, const std::vector<std::string>& params) override {
    sqlite3_stmt* stmt = prepare(sql, params);
    Rows rows;
    int rc;
    while ((rc = sqlite3_step(stmt)) == SQLITE_ROW) {
      auto& row = rows.emplace_back();
      for (int i = 0, n = sqlite3_column_count(stmt); i < n; ++i) {
        const auto* text = reinterpret_cast<const char*>(sqlite3_column_text(stmt, i));
        row.emplace_back(text ? std::string(text, static_cast<std::size_t>(sqlite3_column_bytes(stmt, i))) : std::string());
      }
    }
    finish(stmt, rc, sql);
    return rows;
  }

  long long execute(const std::string& sql, const std::vector<std::string>& params) override {
    sqlite3_stmt* stmt = prepare(sql, params);
    int rc;
    while ((rc = sqlite3_step(stmt)) == SQLITE_ROW) {
    }
    finish(stmt, rc, sql);
    return sqlite3_changes(db_);
  }

  void begin() override { execute("BEGIN IMMEDIATE", {}); }
  void commit() override { execute("COMMIT", {}); }
  void rollback() noexcept override { sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr); }
  bool healthy() const override { return true; }

 private:
  void close() {
    for (auto& [sql, stmt] : statements_) sqlite3_finalize(stmt);
    statements_.clear();
    sqlite3_close(db_);
    db_ = nullptr;
  }

  sqlite3_stmt* prepare(const std::string& sql, const std::vector<std::string>& params) {
    sqlite3_stmt*& stmt = statements_[sql];
    if (!stmt && sqlite3_prepare_v2(db_, sql.c_str(), static_cast<int>(sql.size()), &stmt, nullptr) != SQLITE_OK) {
      statements_.erase(sql);
      throw DatabaseError(path_ + ": " + sqlite3_errmsg(db_) + " in: " + sql);
    }
    sqlite3_reset(stmt);
    sqlite3_clear_bindings(stmt);
    for (std::size_t i = 0; i < params.size(); ++i) {
      std::string name = "$";  // (not "$" + to_string: gcc 12 warns falsely of an overlapping copy there)
      name += std::to_string(i + 1);
      const int at = sqlite3_bind_parameter_index(stmt, name.c_str());
      if (at > 0) sqlite3_bind_text(stmt, at, params[i].data(), static_cast<int>(params[i].size()), SQLITE_TRANSIENT);
    }
    return stmt;
  }

  void finish(sqlite3_stmt* stmt, int rc, const std::string& sql) {
    sqlite3_reset(stmt);
    if (rc == SQLITE_DONE) return;
    const int code = sqlite3_extended_errcode(db_);
    const bool unique = code == SQLITE_CONSTRAINT_PRIMARYKEY || code == SQLITE_CONSTRAINT_UNIQUE;
    throw DatabaseError(path_ + ": " + sqlite3_errmsg(db_) + " in: " + sql, unique);
  }

  std::string path_;
  sqlite3* db_ = nullptr;
  std::map<std::string, sqlite3_stmt*> statements_;
};

}  // namespace

std::unique_ptr<Database> connect_sqlite(const std::string& path) { return std::make_unique<SqliteDatabase>(path); }

}  // namespace ballistic::server
