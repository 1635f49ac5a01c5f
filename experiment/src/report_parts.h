// The report's parts that present what report.cpp gathered (private to the module): its plot
// panels (report_plots.cpp), its JSON objects and Markdown tables (report_tables.cpp), and the sessions
// it reads (report_sessions.cpp). They
// compute no statistics; the summaries come from analysis (summaries.h) through report.cpp.
#pragma once

#include <cmath>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ballistic/analysis/bootstrap.h"
#include "ballistic/analysis/plot.h"
#include "ballistic/experiment/condition_data.h"
#include "ballistic/experiment/config.h"
#include "ballistic/experiment/report.h"

namespace ballistic::experiment {

// A session the report uses: its manifest, the config it ran under and its records.
struct Session {
  logging::Manifest manifest;
  StudyConfig config;
  std::vector<logging::TrialRecord> trials;
};
// The sessions to report under `dir` (report_sessions.cpp): complete ones (and unfinished ones
// with include_incomplete); a damaged one stops the report unless forced, and then gives the
// records that verify. What is not used whole goes into left_out. Throws std::runtime_error
// when none is left.
std::vector<Session> read_sessions(const std::filesystem::path& dir, const ReportOptions& o, std::vector<LeftOut>& left_out);

// Every session's trials, all together and per participant (in id order), gathered once.
struct StudyTrials {
  TrialRefs all;
  std::map<std::string, TrialRefs> by_participant;
};
StudyTrials gather(const std::vector<Session>& sessions);
void write_trials(const std::vector<Session>& sessions, const std::filesystem::path& path);  // trials.csv
std::vector<SessionSummary> session_summaries(const std::vector<Session>& sessions);

// A signed value (Table 2's terms) as the condition's level, a magnitude.
inline double magnitude(const Condition& k, double signed_value) { return std::abs(signed_value - k.signed_value(0.0)); }

// Condition i's colour in every plot (none is red or green, the estimates' colours).
analysis::Colour condition_colour(std::size_t i);
// The axis label of condition k's levels: "|error| (m/s)", or for gravity the distance of the
// constant from -9.8 (the tables give the constant itself).
std::string level_axis_label(const Condition& k);
// A panel drawn over condition k's levels put in Table 2's terms where they differ (gravity:
// the constant G', as the tables give it), so that a plot and a table show one number.
void in_table_terms(const Condition& k, analysis::Panel& p);

// Plots.
analysis::Panel roc_panel(const ConditionSummary& c);  // the condition's rating ROCs: each band's points and binormal curve
// The group threshold and its interval on the condition's fit panel, in green below the pooled one.
void add_group_marker(analysis::Panel& p, const Condition& k, const ConditionSummary& c);
// Both conditions' fitted functions over their data in one panel, each in its colour.
analysis::Panel comparison_panel(const analysis::Data& da, const analysis::Data& db, const analysis::ComparisonResult& r,
                                 const ConditionSummary& ca, const ConditionSummary& cb, const Condition& ka, const Condition& kb,
                                 const ComparisonSummary& s, analysis::Colour colour_a, analysis::Colour colour_b);
// One session's staircases as compact panels (one per staircase of the config), replayed so
// that the reversals are the staircase's own, with each condition's group threshold in green.
std::vector<analysis::Panel> track_panels(const StudyConfig& config, const std::string& participant,
                                          const std::vector<logging::TrialRecord>& trials, const std::vector<ConditionSummary>& rows);

// What the report says of the study beside its summaries and its config.
struct ReportFacts {
  ThresholdTarget target;  // where every threshold was read, and why
  int monte_carlo_samples = 0;  // of the comparisons' whole-function tests
  std::vector<std::string> participants;  // ids, in order
  int sessions = 0;
  int track_sessions = 0;                 // sessions whose staircases staircases.png shows
  struct Plots { bool fits = false, comparisons = false, staircases = false; } plots;  // which PNGs were drawn
};
nlohmann::json report_json(const Report& report, const ReportFacts& facts, const StudyConfig& config);
std::string report_markdown(const Report& report, const ReportFacts& facts, const StudyConfig& config);

// report.json's objects.
nlohmann::json condition_json(const ConditionSummary& c);
nlohmann::json comparison_json(const ComparisonSummary& s);
nlohmann::json sessions_json(const std::vector<SessionSummary>& sessions);

// report.md's sections, each empty when it has nothing to show.
std::string thresholds_table(const std::vector<ConditionSummary>& rows);
std::string recovery_table(const std::vector<ConditionSummary>& rows);      // against planted thresholds
std::string sensitivity_table(const std::vector<ConditionSummary>& rows, const StudyConfig& config);
std::string false_alarm_table(const std::vector<ConditionSummary>& rows);
std::string composite_table(const std::vector<ConditionSummary>& rows);
std::string participants_table(const std::vector<ConditionSummary>& rows, const std::vector<std::string>& people);
std::string roc_table(const std::vector<ConditionSummary>& rows);
std::string comparisons_table(const std::vector<ComparisonSummary>& rows, int monte_carlo_samples);  // p (functions)'s samples
std::string sessions_table(const std::vector<SessionSummary>& sessions);
std::string left_out_section(const std::vector<LeftOut>& left_out);
std::string notes_section(const std::vector<ConditionSummary>& rows);  // why estimates are missing

}  // namespace ballistic::experiment
