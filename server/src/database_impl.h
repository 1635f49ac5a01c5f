// The two databases' connections, for connect_database.
#pragma once

#include <memory>
#include <string>

#include "ballistic/server/database.h"

namespace ballistic::server {

std::unique_ptr<Database> connect_sqlite(const std::string& path);
std::unique_ptr<Database> connect_postgres(const std::string& url);

}  // namespace ballistic::server
