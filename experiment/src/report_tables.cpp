#include "report_parts.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "formatting.h"

namespace ballistic::experiment {

using nlohmann::json;

json comparison_json(const ComparisonSummary& s) {
  return {{"a", s.a}, {"b", s.b}, {"threshold_a", number_or_null(s.threshold_a)}, {"threshold_b", number_or_null(s.threshold_b)},
          {"ratio", number_or_null(s.ratio)}, {"ratio_ci", interval_or_null(s.ratio_ci)},
          {"log_ratio", number_or_null(s.log_ratio)}, {"log_ratio_se", number_or_null(s.log_ratio_se)},
          {"p_threshold", number_or_null(s.p_threshold)},
          {"p_lr", number_or_null(s.p_lr)}, {"p_lr_asymptotic", number_or_null(s.p_lr_asymptotic)},
          {"p_paired", number_or_null(s.p_paired)}, {"participants", s.participants},
          {"participants_left_out", s.participants_left_out}, {"paired_left_out", s.left_out_why}, {"note", s.note}};
}

// A p-value for people: "< 0.001" below that, and "< FLOOR" at a Monte Carlo test's floor (the
// smallest p its samples can give).
std::string p_text(double p, double floor = 0) {
  if (!std::isfinite(p)) return "-";
  if (floor > 0 && p <= floor * (1 + 1e-9)) return "< " + format("%.2g", floor);
  if (p < 0.001) return "< 0.001";
  return format("%.2g", p);
}

// The comparison's answer in one sentence a reader can quote.
std::string comparison_sentence(const ComparisonSummary& s) {
  if (!std::isfinite(s.ratio)) return "No ratio of " + s.b + "'s threshold to " + s.a + "'s: " + (s.note.empty() ? "none could be estimated" : s.note) + ".";
  std::string out = "The threshold in " + s.b + " was " + format("%.2f", s.ratio) + " times that in " + s.a;
  if (std::isfinite(s.ratio_ci[0])) out += " [" + format("%.2f", s.ratio_ci[0]) + ", " + format("%.2f", s.ratio_ci[1]) + "]";
  if (std::isfinite(s.p_threshold)) {
    const std::string p = p_text(s.p_threshold);
    out += ", p " + (p[0] == '<' ? p : "= " + p);
  }
  return out + ".";
}

std::string comparisons_table(const std::vector<ComparisonSummary>& rows, int monte_carlo_samples) {
  if (rows.empty()) return "";
  std::string md = "\n## Comparisons\n\n";
  for (const ComparisonSummary& s : rows) md += comparison_sentence(s) + "\n\n";
  md += "Thresholds are the group thresholds; the ratio is b's over a's (as magnitudes) with its 95 % jackknife interval over "
        "participants, also as a natural log with its standard error. p (thresholds): the likelihood-ratio test of equal "
        "thresholds, each condition's slope, lapse rate and criteria free (chi-squared, 1 df); it answers the question the "
        "ratio does. p (functions): the likelihood-ratio test of one whole psychometric function for both against one each, on "
        "every trial (Monte Carlo). p (paired): the sign-flip test of the participants' log threshold ratios, over those with a "
        "threshold in both conditions.\n\n"
        "| a | b | threshold a | threshold b | ratio | 95 % interval | log ratio (s.e.) | p (thresholds) | p (functions) | "
        "p (paired) | participants paired |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|\n";
  const double floor = monte_carlo_samples > 0 ? 1.0 / (1.0 + monte_carlo_samples) : 0.0;
  for (const ComparisonSummary& s : rows)
    md += "| " + s.a + " | " + s.b + " | " + format("%.3f", s.threshold_a) + " | " + format("%.3f", s.threshold_b) + " | " +
          format("%.2f", s.ratio) + " | [" + format("%.2f", s.ratio_ci[0]) + ", " + format("%.2f", s.ratio_ci[1]) + "] | " +
          format("%.3f (%.3f)", s.log_ratio, s.log_ratio_se) + " | " + p_text(s.p_threshold) + " | " + p_text(s.p_lr, floor) + " | " +
          p_text(s.p_paired) + " | " + std::to_string(s.participants) +
          (s.participants_left_out > 0 ? " (" + std::to_string(s.participants_left_out) + " left out: no threshold in both)" : "") +
          " |\n";
  for (const ComparisonSummary& s : rows)
    for (const std::string& why : s.left_out_why) md += "\n- left out of " + s.a + " vs " + s.b + "'s paired test: " + why;
  return md + (md.back() == '\n' ? "" : "\n");
}

json roc_json(const ConditionSummary& c) {
  json out = json::array();
  for (const auto& r : c.roc)
    out.push_back({{"level", r.level}, {"trials", r.trials}, {"dprime", number_or_null(r.dprime)}, {"dprime_se", number_or_null(r.dprime_se)},
                   {"yes_no_dprime", number_or_null(r.yes_no_dprime)}, {"from_ratings", r.from_ratings}});
  return out;
}

std::string roc_table(const std::vector<ConditionSummary>& rows) {
  std::string md;
  for (const auto& c : rows)
    for (const auto& r : c.roc)
      md += format("| %s | %.3f %s | %d | %.2f ± %.2f | %.2f | %s |\n", c.id.c_str(), r.level, c.unit.c_str(), r.trials, r.dprime, r.dprime_se,
                   r.yes_no_dprime, r.from_ratings ? "ratings" : "yes/no (degenerate ratings)");
  if (md.empty()) return "";
  return "\n## Rating ROC\n\nEach third of a condition's test trials by level against its render mode's catch trials: the "
         "binormal ROC fitted to the 0-9 ratings (d_a with its standard error), beside the yes/no d' of the same trials.\n\n"
         "| condition | mean level | trials | d' (ratings) | d' (yes/no) | from |\n|---|---|---|---|---|---|\n" + md +
         "\n![rating ROCs](roc.png)\n";
}

json condition_json(const ConditionSummary& c) {
  json pj = json::array();
  for (const auto& p : c.participants)
    pj.push_back({{"participant", p.id}, {"threshold", number_or_null(p.threshold)},
                  {"threshold_ci", interval_or_null(p.threshold_ci)}, {"n_trials", p.n_trials},
                  {"note", p.note}, {"flags", p.flags}});
  return {{"id", c.id},
          {"error", c.error},
          {"direction", c.direction},
          {"render", c.render},
          {"unit", c.unit},
          {"threshold", number_or_null(c.threshold)},
          {"threshold_ci", interval_or_null(c.threshold_ci)},
          {"pooled", number_or_null(c.threshold)},
          {"family", model_name(c.family, "")},
          {"group_mean", number_or_null(c.group_mean)},
          {"group_sem", number_or_null(c.group_sem)},
          {"group_ci", interval_or_null(c.group_ci)},
          {"group_n", c.group_n},
          {"group_threshold", number_or_null(c.group_threshold)},
          {"group_threshold_ci", interval_or_null(c.group_threshold_ci)},
          {"group_se", number_or_null(c.group_se)},
          {"group_design_se", number_or_null(c.group_design_se)},
          {"group_family", model_name(c.group_family, "")},
          {"n_trials", c.n_trials},
          {"catch_trials", c.catch_trials},
          {"false_alarm_rate", number_or_null(c.false_alarm_rate)},
          {"paper", c.has_paper ? json(c.paper) : json(nullptr)},
          {"planted", c.has_planted ? json(c.planted) : json(nullptr)},
          {"zero", c.zero},
          {"sensitivity_line", {{"intercept", c.line_intercept}, {"slope", c.line_slope}}},
          {"composite", c.composite ? json{{"horizontal", c.composite->horizontal}, {"vertical", c.composite->vertical},
                                           {"eq8", c.composite->eq8}}
                                    : json(nullptr)},
          {"per_participant", pj},
          {"roc", roc_json(c)},
          {"flags", c.flags},
          {"notes", c.notes}};
}

std::string thresholds_table(const std::vector<ConditionSummary>& rows) {
  std::string md = "## Thresholds (Table 2's terms)\n\nGroup: one fit of every participant's trials with one sensitivity function "
                   "for all and, in yes/no, each participant's own criterion; its 95 % interval leaves out each participant in "
                   "turn (jackknife), and the design's s.e. is what the trials as placed promised were the model true. Pooled: "
                   "one fit of every trial as if from one person, with its bootstrap interval. Mean: the mean of the "
                   "participants' own thresholds with its standard error (the paper's way). Model: the family of highest "
                   "likelihood (group; pooled).\n\n"
                   "| condition | render | group | 95 % interval | s.e. (design) | pooled | 95 % interval | mean ± s.e. (n) | model | trials | paper (Table 2) |\n"
                   "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& c : rows) {
    const std::string paper = c.has_paper ? format("%.3f %s", c.paper, c.unit.c_str()) : "-";
    md += format("| %s | %s | %.3f %s | [%.3f, %.3f] | %.3f (%.3f) | %.3f | [%.3f, %.3f] | %.3f ± %.3f (%d) | %s; %s | %d | %s |\n",
                 c.id.c_str(), c.render.c_str(), c.group_threshold, c.unit.c_str(), c.group_threshold_ci[0], c.group_threshold_ci[1],
                 c.group_se, c.group_design_se, c.threshold, c.threshold_ci[0], c.threshold_ci[1], c.group_mean, c.group_sem, c.group_n,
                 model_name(c.group_family).c_str(), model_name(c.family).c_str(), c.n_trials,
                 paper.c_str());
  }
  return md;
}

// Simulated observers: each estimate beside the planted threshold, off by how much of it.
std::string recovery_table(const std::vector<ConditionSummary>& rows) {
  std::string md;
  for (const auto& c : rows) {
    if (!c.has_planted) continue;
    if (md.empty())
      md = "\n## Against the planted thresholds (simulated observers)\n\nHow far each estimate's magnitude lies from the "
           "threshold the simulation planted, in % of the planted error (+: larger).\n\n| condition | planted | group | pooled | mean of participants |\n"
           "|---|---|---|---|---|\n";
    const double size = std::abs(c.planted - c.zero);
    const auto off = [&](double v) { return format("%.3f (%+.0f %%)", v, 100 * (std::abs(v - c.zero) - size) / size); };
    md += "| " + c.id + " | " + format("%.3f %s", c.planted, c.unit.c_str()) + " | " + off(c.group_threshold) + " | " + off(c.threshold) +
          " | " + off(c.group_mean) + " |\n";
  }
  return md;
}

// Yes/no: each render mode's catch trials and false-alarm rate (every condition of a mode shares them).
std::string false_alarm_table(const std::vector<ConditionSummary>& rows) {
  std::string md;
  std::vector<std::string> seen;
  for (const auto& c : rows) {
    if (c.catch_trials == 0 || std::find(seen.begin(), seen.end(), c.render) != seen.end()) continue;
    seen.push_back(c.render);
    if (md.empty()) md = "\n## False alarms (catch trials, by render mode)\n\n| render | catch trials | false-alarm rate |\n|---|---|---|\n";
    md += format("| %s | %d | %.3f |\n", c.render.c_str(), c.catch_trials, c.false_alarm_rate);
  }
  return md;
}

// Composite conditions against the metric: eq. 8 of the threshold's two parts.
std::string composite_table(const std::vector<ConditionSummary>& rows) {
  std::string md;
  for (const auto& c : rows) {
    if (!c.composite) continue;
    if (md.empty())
      md = "\n## Composite errors against the metric (eq. 8 at the threshold; below 1 the metric calls it unnoticed)\n\n"
           "| condition | horizontal | vertical | eq. 8 |\n|---|---|---|---|\n";
    md += format("| %s | %+.3f m/s | %+.3f m/s | %.2f |\n", c.id.c_str(), c.composite->horizontal, c.composite->vertical, c.composite->eq8);
  }
  return md;
}

std::string sensitivity_table(const std::vector<ConditionSummary>& rows, const StudyConfig& config) {
  std::string md = "\n## Sensitivity (Table 1's form: d' = intercept + slope |E|, fitted with the origin)\n\n| condition | intercept | slope | paper |\n|---|---|---|---|\n";
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const auto pc = config.conditions[i].paper_condition();
    std::string paper = "-";
    if (pc) {
      const core::RegressionLine l = core::table1_line(*pc);
      paper = format("%.2f + %.2f E", l.intercept, l.slope);
    }
    md += format("| %s | %.2f | %.2f | %s |\n", rows[i].id.c_str(), rows[i].line_intercept, rows[i].line_slope, paper.c_str());
  }
  return md;
}

std::string participants_table(const std::vector<ConditionSummary>& rows, const std::vector<std::string>& people) {
  std::string md = "\n## Per participant\n\n| condition |";
  for (const std::string& p : people) md += " " + p + " |";
  md += "\n|---|";
  for (std::size_t i = 0; i < people.size(); ++i) md += "---|";
  md += "\n";
  for (const auto& c : rows) {
    md += "| " + c.id + " |";
    for (const auto& p : c.participants) md += format(" %.3f [%.3f, %.3f] |", p.threshold, p.threshold_ci[0], p.threshold_ci[1]);
    md += "\n";
  }
  return md;
}

json sessions_json(const std::vector<SessionSummary>& sessions) {
  json out = json::array();
  for (const SessionSummary& s : sessions)
    out.push_back({{"participant", s.participant}, {"session", s.session}, {"state", logging::session_state_name(s.state)}, {"response_scheme", s.response_scheme},
                   {"trials", s.counts.trials}, {"put_backs", s.counts.put_backs}, {"shown_late", s.counts.shown_late},
                   {"fast", s.counts.fast}, {"anticipated", s.counts.anticipated}, {"reshown", s.counts.reshown}});
  return out;
}

std::string sessions_table(const std::vector<SessionSummary>& sessions) {
  std::string md = "\n## Sessions\n\nPut back: shown again later (late frames, or a fast answer with reject_fast). Late: counted "
                   "although late. Fast: answered before min_rt. Anticipated: keys pressed during the stimulus. Reshown: the "
                   "stimulus shown again after a pause.\n\n"
                   "| participant | session | state | answers | trials | put back | late | fast | anticipated | reshown |\n"
                   "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const SessionSummary& s : sessions) {
    const TrialCounts& n = s.counts;
    md += "| " + s.participant + " | " + s.session + " | " + std::string(logging::session_state_name(s.state)) + " | " + s.response_scheme + " | " + std::to_string(n.trials) +
          " | " + std::to_string(n.put_backs) + " | " + std::to_string(n.shown_late) + " | " + std::to_string(n.fast) + " | " +
          std::to_string(n.anticipated) + " | " + std::to_string(n.reshown) + " |\n";
  }
  return md;
}

std::string left_out_section(const std::vector<LeftOut>& left_out) {
  if (left_out.empty()) return "";
  std::string md = "\n## Left out\n\nSessions the report did not use whole: unfinished ones (--include-incomplete uses them), "
                   "and damaged ones of which --force used the records that verify.\n\n"
                   "| session | problem | records used | left out |\n|---|---|---|---|\n";
  for (const LeftOut& l : left_out)
    md += "| " + l.session + " | " + l.problem + " | " + std::to_string(l.used) + " | " + std::to_string(l.dropped) + " |\n";
  return md;
}

std::string notes_section(const std::vector<ConditionSummary>& rows) {
  std::string md;
  for (const ConditionSummary& c : rows) {
    for (const std::string& n : c.flags) md += "- **flagged** " + c.id + ", " + n + "\n";
    for (const auto& p : c.participants)
      for (const std::string& n : p.flags) md += "- **flagged** " + c.id + ", " + p.id + ": " + n + "\n";
    for (const std::string& n : c.notes) md += "- " + c.id + ": " + n + "\n";
    for (const auto& p : c.participants)
      if (!p.note.empty()) md += "- " + c.id + ", " + p.id + ": " + p.note + "\n";
  }
  if (md.empty()) return "";
  return "\n## Notes\n\nEstimates above that are missing or came with a warning, in the words of the analysis:\n\n" + md;
}

json report_json(const Report& report, const ReportFacts& facts, const StudyConfig& config) {
  json conditions = json::array(), comparisons = json::array(), left = json::array();
  for (const ConditionSummary& c : report.conditions) conditions.push_back(condition_json(c));
  for (const ComparisonSummary& c : report.comparisons) comparisons.push_back(comparison_json(c));
  for (const LeftOut& l : report.left_out)
    left.push_back({{"session", l.session}, {"problem", l.problem}, {"records_used", l.used}, {"left_out", l.dropped}});
  return {{"study", config.name},
          {"task", core::task_name(config.task)},
          {facts.target.probability ? "target_probability" : "target_dprime", facts.target.value},
          {"target_reason", facts.target.why},
          {"participants", facts.participants.size()},
          {"sessions", facts.sessions},
          {"conditions", conditions},
          {"comparisons", comparisons},
          {"by_session", sessions_json(report.sessions)},
          {"left_out", left}};
}

std::string report_markdown(const Report& report, const ReportFacts& facts, const StudyConfig& config) {
  const std::vector<ConditionSummary>& rows = report.conditions;
  std::ostringstream md;
  md << "# " << config.name << ": thresholds at " << target_text(facts.target.probability, facts.target.value) << "\n\n";
  md << facts.participants.size() << " participants, " << facts.sessions << " sessions, task "
     << (config.task == core::Task::YesNo ? "yes/no" : "2AFC") << ". Thresholds are read at " << target_text(facts.target.probability, facts.target.value)
     << ": " << facts.target.why << ".\n\n";
  md << thresholds_table(rows) << recovery_table(rows) << sensitivity_table(rows, config) << false_alarm_table(rows)
     << composite_table(rows) << participants_table(rows, facts.participants) << roc_table(rows) << comparisons_table(report.comparisons, facts.monte_carlo_samples)
     << (facts.plots.comparisons ? "\n![comparisons](comparisons.png)\n" : "") << sessions_table(report.sessions)
     << left_out_section(report.left_out) << notes_section(rows);
  md << "\n## Plots\n\n";
  if (facts.plots.fits)
    md << "Each condition's pooled fit over its trials (binned by level; area: trials), with the pooled threshold (red) and the "
          "group threshold (green) and their 95 % intervals:\n\n![fits](fits.png)\n\n";
  if (facts.plots.staircases)
    md << "Every participant's staircases (a row per session"
       << (facts.sessions > facts.track_sessions ? ", the first " + std::to_string(facts.track_sessions) : std::string())
       << "; a column per staircase): filled, a positive answer; ring, a negative one; red rings, reversals; green, the group "
          "threshold.\n\n![staircases](staircases.png)\n\n";
  md << "All trials: `trials.csv`.\n";
  return md.str();
}

}  // namespace ballistic::experiment
