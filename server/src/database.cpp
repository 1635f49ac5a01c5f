#include "ballistic/server/database.h"

#include "database_impl.h"

namespace ballistic::server {

bool is_postgres_url(const std::string& url) { return url.rfind("postgresql://", 0) == 0 || url.rfind("postgres://", 0) == 0; }

std::string sqlite_path(const std::string& url) { return url.rfind("sqlite:", 0) == 0 ? url.substr(7) : url; }

std::unique_ptr<Database> connect_database(const std::string& url) {
  if (is_postgres_url(url)) return connect_postgres(url);
  return connect_sqlite(sqlite_path(url));
}

}  // namespace ballistic::server
