#include "report_parts.h"

#include <algorithm>
#include <set>
#include <stdexcept>

namespace ballistic::experiment {

namespace fs = std::filesystem;

namespace {

// The study a session belongs to: its manifest's, or without one its folder's (STUDY/PARTICIPANT/SESSION).
std::string study_of(const logging::SessionCheck& check) {
  return check.manifest_read ? check.manifest.study : check.dir.parent_path().parent_path().filename().string();
}

// The sessions of the one study to report: o.study's, or the only study's. Throws naming the
// studies when there are several and none was chosen, or the chosen one is not there.
std::vector<logging::SessionCheck> one_study(std::vector<logging::SessionCheck> checks, const fs::path& dir, const ReportOptions& o) {
  std::set<std::string> studies;
  for (const logging::SessionCheck& c : checks) studies.insert(study_of(c));
  std::string names;
  for (const std::string& s : studies) names += (names.empty() ? "" : ", ") + s;
  if (o.study.empty() && studies.size() > 1)
    throw std::runtime_error(dir.string() + ": holds sessions of " + std::to_string(studies.size()) + " studies (" + names +
                             "); a report is of one: --study NAME picks it");
  if (!o.study.empty() && !studies.count(o.study))
    throw std::runtime_error(dir.string() + ": no sessions of study '" + o.study + "' (it holds " + names + ")");
  if (!o.study.empty())
    checks.erase(std::remove_if(checks.begin(), checks.end(), [&](const logging::SessionCheck& c) { return study_of(c) != o.study; }),
                 checks.end());
  return checks;
}

}  // namespace

std::vector<Session> read_sessions(const fs::path& dir, const ReportOptions& o, std::vector<LeftOut>& left_out) {
  std::vector<Session> sessions;
  for (const logging::SessionCheck& check : one_study(check_sessions(dir), dir, o)) {
    if (check.ok() && check.manifest.state != logging::SessionState::Complete && !o.include_incomplete) {
      left_out.push_back({check.dir.string(), "the session is " + std::string(logging::session_state_name(check.manifest.state)) + ", not complete (--include-incomplete uses it)", 0,
                          static_cast<int>(check.log.trials.size())});
      continue;
    }
    if (!check.ok() && !o.force)
      throw std::runtime_error(check.problem + "; `ballistic verify " + dir.string() + "` lists every damaged session, " +
                               "`report --force` uses the records that verify and lists what it leaves out");
    if (!check.manifest_read) {  // forced: without its manifest the session's config and counts are unknown
      left_out.push_back({check.dir.string(), check.problem, 0, static_cast<int>(check.log.trials.size())});
      continue;
    }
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

namespace {
// Whether `dir` holds a folder: a session folder holds files only.
bool holds_folders(const fs::path& dir) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.is_directory(ec)) return true;
  return false;
}
}  // namespace

std::vector<logging::SessionCheck> check_sessions(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw std::runtime_error(dir.string() + ": no such folder");
  // Every folder holding a manifest, and every folder named session-N with no folder in it (a
  // participant or study may be called session-5): a session whose manifest went missing is found too.
  std::set<fs::path> found;
  for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    const fs::path& p = it->path();
    if (p.filename() == "manifest.json") found.insert(p.parent_path());
    else if (logging::session_number(p) != ~0ULL && it->is_directory(ec) && !holds_folders(p)) found.insert(p);
  }
  if (ec) throw std::runtime_error(dir.string() + ": cannot be read (" + ec.message() + ")");
  if (found.empty()) throw std::runtime_error(dir.string() + ": no sessions (manifest.json) found");
  std::vector<fs::path> ordered(found.begin(), found.end());
  // Folder order, sessions by number (session-999 before session-1000).
  std::sort(ordered.begin(), ordered.end(), [](const fs::path& a, const fs::path& b) {
    if (a.parent_path() != b.parent_path()) return a.parent_path() < b.parent_path();
    return std::pair{logging::session_number(a), a.filename()} < std::pair{logging::session_number(b), b.filename()};
  });
  std::vector<logging::SessionCheck> checks;
  for (const fs::path& d : ordered) {
    try {
      checks.push_back(logging::check_session(d));
    } catch (const std::runtime_error& e) {  // no manifest, or not one: the others are still checked
      logging::SessionCheck c;
      c.dir = d;
      c.log = logging::read_log(d / "trials.jsonl");
      c.manifest_read = false;
      c.problem = std::string(e.what()) + " (the log holds " + std::to_string(c.log.trials.size()) + " records)";
      checks.push_back(std::move(c));
    }
  }
  return checks;
}

}  // namespace ballistic::experiment
