// PostgreSQL behind Database, through libpq: text parameters and results, synchronous commits
// (the server's default), the connection's health read from libpq.
#include <libpq-fe.h>

#include <cstring>
#include <memory>
#include <string>

#include "database_impl.h"

namespace ballistic::server {
namespace {

// The URL without its password, for messages.
std::string shown_url(const std::string& url) {
  const auto at = url.find('@'), scheme = url.find("://");
  if (at == std::string::npos || scheme == std::string::npos) return url;
  const auto colon = url.find(':', scheme + 3);
  return colon != std::string::npos && colon < at ? url.substr(0, colon) + ":***" + url.substr(at) : url;
}

class PostgresDatabase : public Database {
 public:
  explicit PostgresDatabase(const std::string& url) : shown_(shown_url(url)), conn_(PQconnectdb(url.c_str())) {
    if (!conn_ || PQstatus(conn_) != CONNECTION_OK) {
      const std::string why = conn_ ? PQerrorMessage(conn_) : "out of memory";
      PQfinish(conn_);
      throw DatabaseError(shown_ + ": cannot connect (" + trimmed(why) + ")");
    }
    try {
      run("SET client_min_messages = warning", {});
      run("SET synchronous_commit = on", {});  // a commit is on disk when it returns, whatever the server's default
    } catch (...) {
      PQfinish(conn_);
      throw;
    }
  }
  ~PostgresDatabase() override { PQfinish(conn_); }

  Rows query(const std::string& sql, const std::vector<std::string>& params) override {
    const Result r = run(sql, params);
    Rows rows(static_cast<std::size_t>(PQntuples(r.get())));
    for (int i = 0; i < PQntuples(r.get()); ++i)
      for (int j = 0; j < PQnfields(r.get()); ++j)
        rows[static_cast<std::size_t>(i)].emplace_back(PQgetvalue(r.get(), i, j), static_cast<std::size_t>(PQgetlength(r.get(), i, j)));
    return rows;
  }

  long long execute(const std::string& sql, const std::vector<std::string>& params) override {
    const Result r = run(sql, params);
    const char* n = PQcmdTuples(r.get());
    return n && *n ? std::stoll(n) : 0;
  }

  void begin() override { run("BEGIN", {}); }
  void commit() override { run("COMMIT", {}); }
  void rollback() noexcept override { PQclear(PQexec(conn_, "ROLLBACK")); }
  bool healthy() const override { return PQstatus(conn_) == CONNECTION_OK; }

 private:
  using Result = std::unique_ptr<PGresult, decltype(&PQclear)>;

  // libpq's message on one line.
  static std::string trimmed(const std::string& s) {
    std::string out;
    for (char c : s) {
      if (c == '\n' || c == '\t') c = ' ';
      if (c != ' ' || (!out.empty() && out.back() != ' ')) out += c;
    }
    while (!out.empty() && out.back() == ' ') out.pop_back();
    return out;
  }

  Result run(const std::string& sql, const std::vector<std::string>& params) {
    std::vector<const char*> values;
    for (const std::string& p : params) values.push_back(p.c_str());
    Result r(PQexecParams(conn_, sql.c_str(), static_cast<int>(values.size()), nullptr, values.data(), nullptr, nullptr, 0), &PQclear);
    const ExecStatusType status = r ? PQresultStatus(r.get()) : PGRES_FATAL_ERROR;
    if (status == PGRES_COMMAND_OK || status == PGRES_TUPLES_OK) return r;
    const char* state = r ? PQresultErrorField(r.get(), PG_DIAG_SQLSTATE) : nullptr;
    throw DatabaseError(shown_ + ": " + trimmed(PQerrorMessage(conn_)) + " in: " + sql, state && std::strcmp(state, "23505") == 0);
  }

  std::string shown_;
  PGconn* conn_;
};

}  // namespace

std::unique_ptr<Database> connect_postgres(const std::string& url) { return std::make_unique<PostgresDatabase>(url); }

}  // namespace ballistic::server
