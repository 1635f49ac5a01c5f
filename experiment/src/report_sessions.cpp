#include "report_parts.h"

#include <algorithm>
#include <stdexcept>

namespace ballistic::experiment {

namespace fs = std::filesystem;

std::vector<Session> read_sessions(const fs::path& dir, const ReportOptions& o, std::vector<LeftOut>& left_out) {
  std::vector<Session> sessions;
  for (const logging::SessionCheck& check : check_sessions(dir)) {
    if (check.ok() && check.manifest.state != logging::SessionState::Complete && !o.include_incomplete) {
      left_out.push_back({check.dir.string(), "the session is " + std::string(logging::session_state_name(check.manifest.state)) + ", not complete (--include-incomplete uses it)", 0,
                          static_cast<int>(check.log.trials.size())});
      continue;
    }
    if (!check.ok() && !o.force)
      throw std::runtime_error(check.problem + "; `ballistic verify " + dir.string() + "` lists every damaged session, " +
                               "`report --force` uses the records that verify and lists what it leaves out");
    Session s;
    s.manifest = check.manifest;
    s.config = parse_config(s.manifest.config, check.dir / "manifest.json");
    s.trials = check.log.trials;
    if (!check.ok()) {
      s.trials.insert(s.trials.end(), check.log.salvaged.begin(), check.log.salvaged.end());
      const int counted = check.manifest.state == logging::SessionState::Running ? 0 : check.manifest.trials;
      const int dropped = std::max(static_cast<int>(check.log.bad_lines.size()), counted - static_cast<int>(s.trials.size()));
      left_out.push_back({check.dir.string(), check.problem, static_cast<int>(s.trials.size()), dropped});
    }
    sessions.push_back(std::move(s));
  }
  if (sessions.empty())
    throw std::runtime_error(dir.string() + ": no complete sessions (" + std::to_string(left_out.size()) +
                             " unfinished; --include-incomplete uses them)");
  return sessions;
}


StudyTrials gather(const std::vector<Session>& sessions) {
  StudyTrials t;
  for (const Session& s : sessions) {
    TrialRefs& mine = t.by_participant[s.manifest.participant];
    for (const auto& r : s.trials) {
      t.all.push_back(&r);
      mine.push_back(&r);
    }
  }
  return t;
}

void write_trials(const std::vector<Session>& sessions, const fs::path& path) {
  std::vector<logging::CsvRow> rows;
  for (const Session& s : sessions)
    for (const auto& t : s.trials) rows.push_back({s.manifest.study, s.manifest.participant, s.manifest.session, t});
  logging::write_trials_csv(path, rows);
}

std::vector<SessionSummary> session_summaries(const std::vector<Session>& sessions) {
  std::vector<SessionSummary> out;
  for (const Session& s : sessions)
    out.push_back({s.manifest.participant, s.manifest.session, s.manifest.state,
                   s.manifest.response_scheme.value_or(response_scheme_name(s.config.response)), count_trials(s.trials)});
  return out;
}

std::vector<logging::SessionCheck> check_sessions(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw std::runtime_error(dir.string() + ": no such folder");
  std::vector<fs::path> found;
  for (const auto& e : fs::recursive_directory_iterator(dir, ec))
    if (e.path().filename() == "manifest.json") found.push_back(e.path().parent_path());
  if (found.empty()) throw std::runtime_error(dir.string() + ": no sessions (manifest.json) found");
  std::sort(found.begin(), found.end());
  std::vector<logging::SessionCheck> checks;
  for (const fs::path& d : found) checks.push_back(logging::check_session(d));
  return checks;
}

}  // namespace ballistic::experiment
