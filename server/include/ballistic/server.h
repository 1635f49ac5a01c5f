// ballistic::server: the study server. A database of sessions (SQLite or PostgreSQL), the API
// over the session engine, HTTP, the participant's page, simulated participants over HTTP, and
// export to the lab's folders.
#pragma once

#include "ballistic/server/client_files.h"
#include "ballistic/server/database.h"
#include "ballistic/server/export.h"
#include "ballistic/server/http.h"
#include "ballistic/server/participate.h"
#include "ballistic/server/service.h"
#include "ballistic/server/store.h"
#include "ballistic/server/wire.h"
