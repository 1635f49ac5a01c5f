#include "ballistic/server/export.h"

#include "ballistic/core/atomic_file.h"
#include "ballistic/logging/log.h"

namespace ballistic::server {

ExportSummary export_sessions(StudyStore& store, const std::filesystem::path& out, const std::string& study) {
  ExportSummary summary;
  // Each session's row is read before its lines: a session a server is still writing is exported
  // running (its manifest as begun) with every line stored by then, which verifies.
  for (const SessionRow& row : store.sessions(study)) {
    const std::vector<std::string> lines = store.trial_lines(row.study, row.participant);
    std::string log;
    for (const std::string& line : lines) log += line + "\n";
    const std::filesystem::path dir = logging::create_session(out, row.study, row.participant, logging::session_number(row.session));
    core::write_file_atomically(dir / "trials.jsonl", log);
    core::write_file_atomically(dir / "manifest.json", row.manifest);  // the log first: the manifest vouches for it
    ++summary.sessions;
    summary.complete += row.state == "complete";
    summary.trials += static_cast<long long>(lines.size());
  }
  return summary;
}

}  // namespace ballistic::server
