// A database's sessions written in the lab's folder layout (logging/log.h):
// OUT/STUDY/PARTICIPANT/session-NNN/{manifest.json, trials.jsonl}, the log lines exactly as
// stored (checksummed), so that `verify` and `report` read an online study as a lab one.
#pragma once

#include <filesystem>
#include <string>

#include "ballistic/server/store.h"

namespace ballistic::server {

struct ExportSummary {
  int sessions = 0, complete = 0;
  long long trials = 0;
};

// Every session of `study` (all studies: empty), the store opened with Schema::MustExist. It may
// run beside servers writing the database. Session folders are made exclusively: one that
// exists already is refused with std::runtime_error naming it, before anything of it is written.
ExportSummary export_sessions(StudyStore& store, const std::filesystem::path& out, const std::string& study = "");

}  // namespace ballistic::server
