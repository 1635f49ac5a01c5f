// ballistic::logging: the only owner of the session files. Trial records and their one schema,
// the manifest, the fsync'd append-only trial log with torn-tail recovery, session folders and
// the trials CSV. Depends on core (nlohmann-json privately).
//
// The namespace scheme, the same in every module, is written once in ballistic/core.h.
#pragma once

#include "ballistic/logging/log.h"
