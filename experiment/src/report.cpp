#include "ballistic/experiment/report.h"

#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "ballistic/analysis/bootstrap.h"
#include "ballistic/analysis/detection.h"
#include "ballistic/analysis/plot.h"
#include "ballistic/experiment/config.h"
#include "ballistic/logging/log.h"
#include "ballistic/staircase/observer.h"

namespace ballistic::experiment {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct Session {
  logging::Manifest manifest;
  StudyConfig config;
  std::vector<logging::TrialRecord> trials;
};

// The Table 2 value of a paper condition, from Table 1's lines solved at the target.
std::optional<double> paper_threshold(const Condition& k, double target) {
  const std::string pc = k.paper_condition();
  if (pc.empty()) return std::nullopt;
  const staircase::RegressionLine l = staircase::table1_line(staircase::parse_condition(pc));
  return k.signed_value((target - l.intercept) / l.slope);
}

analysis::Data data_for(const std::vector<const logging::TrialRecord*>& trials, const std::string& id, bool yes_no) {
  std::vector<double> level;
  std::vector<int> resp;
  for (const auto* r : trials) {
    if (r->put_back) continue;
    if (r->kind == "test" && r->condition == id) { level.push_back(r->level); resp.push_back(r->positive); }
    if (yes_no && r->kind == "catch") { level.push_back(0.0); resp.push_back(r->positive); }
  }
  return analysis::Data::trials(level, resp);
}

}  // namespace

std::vector<ConditionSummary> write_report(const fs::path& dir, const fs::path& out, const ReportOptions& o) {
  std::vector<Session> sessions;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw std::runtime_error(dir.string() + ": no such folder");
  for (const auto& e : fs::recursive_directory_iterator(dir, ec)) {
    if (e.path().filename() != "manifest.json") continue;
    Session s;
    s.manifest = logging::read_manifest(e.path());
    s.config = parse_config(s.manifest.config, e.path());
    s.trials = logging::read_log(e.path().parent_path() / "trials.jsonl").trials;
    sessions.push_back(std::move(s));
  }
  if (sessions.empty()) throw std::runtime_error(dir.string() + ": no sessions (manifest.json) found");
  fs::create_directories(out, ec);
  if (ec) throw std::runtime_error(out.string() + ": cannot create (" + ec.message() + ")");

  // All trials, as CSV.
  std::vector<logging::CsvRow> rows;
  for (const Session& s : sessions)
    for (const auto& t : s.trials) rows.push_back({s.manifest.study, s.manifest.participant, s.manifest.session, t});
  logging::write_trials_csv(out / "trials.csv", rows);

  const StudyConfig& config = sessions.front().config;  // the study's conditions
  const bool yes_no = config.task == Task::YesNo;
  analysis::FitOptions fo;
  fo.family = analysis::Family::SignalDetection;
  fo.task = yes_no ? analysis::Task::YesNo : analysis::Task::TwoInterval;
  analysis::BootstrapOptions bo;
  bo.samples = o.bootstrap;
  bo.seed = o.seed;
  bo.target = analysis::Target::dprime(o.target_dprime);

  std::vector<ConditionSummary> out_rows;
  std::vector<analysis::Panel> fit_panels;
  json conditions = json::array();
  for (const Condition& k : config.conditions) {
    ConditionSummary c;
    c.id = k.id;
    c.error = std::string(variety_name(k.variety));
    c.direction = k.variety == ErrorVariety::Gravity ? (k.sign > 0 ? "decreased" : "increased") : (k.sign > 0 ? "acceleration" : "deceleration");
    c.render = k.render == Render::Sphere ? "sphere" : "human";
    c.unit = k.unit();
    std::vector<const logging::TrialRecord*> all;
    for (const Session& s : sessions)
      for (const auto& t : s.trials) all.push_back(&t);
    const analysis::Data d = data_for(all, k.id, yes_no);
    for (const auto* t : all) c.n_trials += t->kind == "test" && t->condition == k.id && !t->put_back;
    try {
      const analysis::FitResult f = analysis::fit(d, fo);
      const analysis::BootstrapResult b = analysis::bootstrap(d, fo, f, bo);
      c.threshold = k.signed_value(b.threshold);
      const double lo = k.signed_value(b.threshold_ci[0]), hi = k.signed_value(b.threshold_ci[1]);
      c.threshold_ci = {std::min(lo, hi), std::max(lo, hi)};
      analysis::Panel p = analysis::psychometric_panel(d, f, b.threshold, b.threshold_ci, "|error| (" + c.unit + ")");
      p.title = k.id + ": " + p.title;
      fit_panels.push_back(p);
      // Table 1-like: d' in three bins of level (terciles of the tested levels), regressed with the origin.
      std::vector<std::pair<double, bool>> tests;
      double fa = 0, noise = 0;
      for (const auto* t : all) {
        if (t->put_back) continue;
        if (t->kind == "test" && t->condition == k.id) tests.push_back({t->level, t->positive});
        if (t->kind == "catch") { noise += 1; fa += t->positive; }
      }
      std::sort(tests.begin(), tests.end());
      std::vector<double> e, dp;
      for (int bin = 0; bin < 3 && tests.size() >= 9; ++bin) {
        const std::size_t a = tests.size() * bin / 3, z = tests.size() * (bin + 1) / 3;
        double sum = 0, hits = 0;
        for (std::size_t i = a; i < z; ++i) { sum += tests[i].first; hits += tests[i].second; }
        const double n = static_cast<double>(z - a);
        e.push_back(sum / n);
        dp.push_back(yes_no ? analysis::dprime_yes_no(hits, n, fa, std::max(noise, 1.0))
                            : analysis::dprime_2afc(std::clamp((hits + 0.5) / (n + 1), 0.01, 0.99)));
      }
      if (!e.empty()) {
        const analysis::Line line = analysis::regression_with_origin(e, dp);
        c.line_intercept = line.intercept;
        c.line_slope = line.slope;
      }
    } catch (const std::exception& ex) {
      c.threshold = NAN;
    }
    if (const auto p = paper_threshold(k, o.target_dprime)) { c.paper = *p; c.has_paper = true; }
    const std::string observer = k.observer.empty() ? config.observer : k.observer;
    if (observer == "paper" && c.has_paper) { c.planted = c.paper; c.has_planted = true; }
    // Per participant.
    std::set<std::string> people;
    for (const Session& s : sessions) people.insert(s.manifest.participant);
    for (const std::string& person : people) {
      std::vector<const logging::TrialRecord*> mine;
      for (const Session& s : sessions)
        if (s.manifest.participant == person)
          for (const auto& t : s.trials) mine.push_back(&t);
      try {
        const analysis::FitResult f = analysis::fit(data_for(mine, k.id, yes_no), fo);
        c.participants.push_back({person, k.signed_value(analysis::threshold(f, bo.target))});
      } catch (const std::exception&) {
        c.participants.push_back({person, NAN});
      }
    }
    json pj = json::array();
    for (const auto& [who, t] : c.participants) pj.push_back({{"participant", who}, {"threshold", std::isfinite(t) ? json(t) : json(nullptr)}});
    conditions.push_back({{"id", c.id},
                          {"error", c.error},
                          {"direction", c.direction},
                          {"render", c.render},
                          {"unit", c.unit},
                          {"threshold", std::isfinite(c.threshold) ? json(c.threshold) : json(nullptr)},
                          {"threshold_ci", json::array({c.threshold_ci[0], c.threshold_ci[1]})},
                          {"n_trials", c.n_trials},
                          {"paper", c.has_paper ? json(c.paper) : json(nullptr)},
                          {"planted", c.has_planted ? json(c.planted) : json(nullptr)},
                          {"sensitivity_line", {{"intercept", c.line_intercept}, {"slope", c.line_slope}}},
                          {"participants", pj}});
    out_rows.push_back(c);
  }

  // Staircase tracks: the first session's staircases.
  std::vector<analysis::Panel> tracks;
  {
    const Session& s = sessions.front();
    std::map<int, std::vector<const logging::TrialRecord*>> by_stair;
    for (const auto& t : s.trials) if (t.kind == "test" && t.staircase >= 0 && !t.put_back) by_stair[t.staircase].push_back(&t);
    for (const auto& [stair, list] : by_stair) {
      std::vector<double> levels;
      std::vector<bool> pos;
      std::vector<int> reversals;
      int last_dir = 0;
      for (std::size_t i = 0; i < list.size(); ++i) {
        levels.push_back(list[i]->level);
        pos.push_back(list[i]->positive);
        if (i > 0) {
          const int dir = list[i]->level < list[i - 1]->level ? -1 : list[i]->level > list[i - 1]->level ? 1 : 0;
          if (dir != 0 && last_dir != 0 && dir != last_dir) reversals.push_back(static_cast<int>(i - 1));
          if (dir != 0) last_dir = dir;
        }
      }
      analysis::Panel p = analysis::staircase_panel(levels, pos, reversals, "level (" + std::string(list.front()->level_unit) + ")");
      p.title = list.front()->condition + ", staircase " + std::to_string(stair) + " (" + s.manifest.participant + ")";
      tracks.push_back(p);
    }
  }
  if (!fit_panels.empty()) analysis::write_png(fit_panels, out / "fits.png", 900, 420);
  if (!tracks.empty()) analysis::write_png(tracks, out / "staircases.png", 900, 320);

  std::set<std::string> people;
  for (const Session& s : sessions) people.insert(s.manifest.participant);
  const json report{{"study", config.name},
                    {"task", yes_no ? "yesno" : "2afc"},
                    {"target_dprime", o.target_dprime},
                    {"participants", people.size()},
                    {"sessions", sessions.size()},
                    {"conditions", conditions}};
  std::ofstream(out / "report.json") << report.dump(2) << '\n';

  std::ofstream md(out / "report.md");
  md << "# " << config.name << ": thresholds at d' = " << o.target_dprime << "\n\n";
  md << people.size() << " participants, " << sessions.size() << " sessions, task " << (yes_no ? "yes/no" : "2AFC") << ".\n\n";
  md << "## Thresholds (Table 2's terms)\n\n| condition | render | threshold | 95 % interval | trials | paper (Table 2) |\n|---|---|---|---|---|---|\n";
  char buf[256];
  for (const auto& c : out_rows) {
    std::snprintf(buf, sizeof buf, "| %s | %s | %.3f %s | [%.3f, %.3f] | %d | %s |\n", c.id.c_str(), c.render.c_str(), c.threshold,
                  c.unit.c_str(), c.threshold_ci[0], c.threshold_ci[1], c.n_trials,
                  c.has_paper ? (std::to_string(c.paper).substr(0, 7) + " " + c.unit).c_str() : "-");
    md << buf;
  }
  md << "\n## Sensitivity (Table 1's form: d' = intercept + slope |E|, fitted with the origin)\n\n| condition | intercept | slope | paper |\n|---|---|---|---|\n";
  for (const auto& c : out_rows) {
    std::string paper = "-";
    const Condition* k = nullptr;
    for (const Condition& cc : config.conditions) if (cc.id == c.id) k = &cc;
    if (k && !k->paper_condition().empty()) {
      const auto l = staircase::table1_line(staircase::parse_condition(k->paper_condition()));
      std::snprintf(buf, sizeof buf, "%.2f + %.2f E", l.intercept, l.slope);
      paper = buf;
    }
    std::snprintf(buf, sizeof buf, "| %s | %.2f | %.2f | %s |\n", c.id.c_str(), c.line_intercept, c.line_slope, paper.c_str());
    md << buf;
  }
  md << "\n## Per participant\n\n| condition |";
  for (const auto& p : people) md << ' ' << p << " |";
  md << "\n|---|";
  for (std::size_t i = 0; i < people.size(); ++i) md << "---|";
  md << "\n";
  for (const auto& c : out_rows) {
    md << "| " << c.id << " |";
    for (const auto& [who, t] : c.participants) { std::snprintf(buf, sizeof buf, " %.3f |", t); md << buf; }
    md << "\n";
  }
  md << "\n![fits](fits.png)\n\n![staircases](staircases.png)\n\nAll trials: `trials.csv`.\n";
  return out_rows;
}

}  // namespace ballistic::experiment
