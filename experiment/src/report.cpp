#include "ballistic/experiment/report.h"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <future>
#include <map>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "ballistic/analysis/bootstrap.h"
#include "ballistic/analysis/detection.h"
#include "ballistic/analysis/group.h"
#include "ballistic/analysis/metric.h"
#include "ballistic/analysis/plot.h"
#include "ballistic/core/atomic_file.h"
#include "ballistic/core/normal.h"
#include "ballistic/core/random.h"
#include "ballistic/experiment/condition_data.h"
#include "ballistic/experiment/config.h"
#include "ballistic/experiment/session.h"
#include "ballistic/logging/log.h"
#include "drawing.h"
#include "report_parts.h"
#include "formatting.h"

namespace ballistic::experiment {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using Trials = TrialRefs;

// The Table 2 value of a paper condition, from Table 1's lines solved at the target.
std::optional<double> paper_threshold(const Condition& k, double target) {
  const auto pc = k.paper_condition();
  if (!pc) return std::nullopt;
  const core::RegressionLine l = core::table1_line(*pc);
  return k.signed_value((target - l.intercept) / l.slope);
}

// The catch trials that count for condition k (those of its render mode) and their "error" answers.
struct NoiseTrials { int trials = 0, false_alarms = 0; };
NoiseTrials noise_trials(const Trials& all, const Condition& k) {
  NoiseTrials n;
  for (const auto* t : all)
    if (is_noise_for(*t, k)) { ++n.trials; n.false_alarms += t->positive; }
  return n;
}

// Table 1's form of the condition's trials (analysis::sensitivity_line).
void add_sensitivity_line(const Trials& all, const Condition& k, core::Task task, const NoiseTrials& noise, ConditionSummary& c) {
  std::vector<analysis::LevelResponse> tests;
  for (const auto* t : all)
    if (counts_for(*t, k)) tests.push_back({t->level, t->positive});
  const analysis::Line line = analysis::sensitivity_line(std::move(tests), task, noise.false_alarms, noise.trials);
  c.line_intercept = line.intercept;
  c.line_slope = line.slope;
}

// With ratings: the condition's rated test trials by level against its render mode's catch
// trials (analysis::rating_roc_bands).
void add_roc(const Trials& all, const Condition& k, ConditionSummary& c) {
  std::vector<analysis::RatedTrial> tests;
  analysis::RatingData noise;
  for (const auto* t : all) {
    if (t->rating < 0 || t->rating > 9) continue;
    if (counts_for(*t, k)) tests.push_back({t->level, t->rating, t->positive});
    if (is_noise_for(*t, k)) {
      noise.noise[t->rating] += 1;
      noise.noise_n += 1;
      noise.noise_yes += t->positive;
    }
  }
  c.roc = analysis::rating_roc_bands(std::move(tests), noise);
}

struct Fitting {
  ThresholdTarget target;  // as bootstrap.target, and why
  analysis::FitOptions fit;
  analysis::BootstrapOptions bootstrap;
  bool yes_no = true;
  std::vector<core::Family> families;  // the models a condition's pooled fit chooses among
};

// The target of the report's options, or else the config's.
ThresholdTarget target_for(const StudyConfig& config, const ReportOptions& o) {
  if (o.target_probability) {
    const std::string why = target_probability_problem(config.task, *o.target_probability);
    if (!why.empty()) throw std::runtime_error("--target-probability: " + why);
    return {true, *o.target_probability, "--target-probability"};
  }
  if (o.target_dprime) return {false, *o.target_dprime, "--target-dprime"};
  return config.target;
}

Fitting fitting_for(const StudyConfig& config, const ReportOptions& o) {
  Fitting f;
  f.target = target_for(config, o);
  f.yes_no = config.task == core::Task::YesNo;
  f.fit.family = core::Family::SignalDetection;
  f.fit.task = config.task;
  f.bootstrap.samples = o.bootstrap;
  f.bootstrap.seed = o.seed;
  f.bootstrap.threads = o.threads;
  f.bootstrap.target = analysis_target(f.target);
  // Cumulative normal and logistic are not among them: in yes/no they explain the catch trials'
  // false alarms by their own lower tail instead of a guess rate, which makes their d' nonsense.
  f.families = {core::Family::SignalDetection, core::Family::SignalDetectionLinear, core::Family::Weibull};
  return f;
}

// The pooled fit of one condition with its bootstrap interval (analysis::pooled_threshold); its
// plot panel, if it fits.
// The lowest positive and the highest level of the data (NaN without any).
std::array<double, 2> tested_range(const std::vector<analysis::Data>& data) {
  std::array<double, 2> r{INFINITY, -INFINITY};
  for (const analysis::Data& d : data)
    for (double x : d.level)
      if (x > 0) r = {std::min(r[0], x), std::max(r[1], x)};
  return std::isfinite(r[0]) ? r : std::array<double, 2>{NAN, NAN};
}

// `flags` into the condition's, each after `what`.
void add_flags(const char* what, const std::vector<std::string>& flags, ConditionSummary& c) {
  for (const std::string& s : flags) c.flags.push_back(std::string(what) + ": " + s);
}

std::optional<analysis::Panel> add_pooled_fit(const Trials& all, const analysis::Data& d, const Condition& k, const Fitting& f,
                                              const NoiseTrials& noise, analysis::Colour colour, ConditionSummary& c) {
  for (const auto* t : all) c.n_trials += counts_for(*t, k);
  const analysis::ThresholdSummary pooled = analysis::pooled_threshold(d, f.fit, f.families, f.bootstrap);
  if (!pooled.message.empty()) c.notes.push_back("pooled fit: " + pooled.message);
  bool at_bound = false;
  try {
    at_bound = pooled.ok && analysis::slope_at_bound(d, f.fit, pooled.fit);
  } catch (const std::invalid_argument&) {
  }
  add_flags("pooled", analysis::estimate_flags(pooled.ok ? pooled.threshold : NAN, pooled.ci, at_bound, tested_range({d})), c);
  c.threshold = k.signed_value(pooled.threshold);
  if (!pooled.ok) return std::nullopt;
  c.family = pooled.fit.family;
  const double lo = k.signed_value(pooled.ci[0]), hi = k.signed_value(pooled.ci[1]);
  c.threshold_ci = {std::min(lo, hi), std::max(lo, hi)};
  c.threshold_samples = pooled.samples;
  analysis::Panel p = analysis::psychometric_panel(d, pooled.fit, pooled.threshold, pooled.ci, level_axis_label(k));  // NaN ends: none drawn
  p.title = k.id + ": " + p.title;
  for (analysis::Series& s : p.series) s.colour = colour;
  add_sensitivity_line(all, k, f.fit.task, noise, c);
  return p;
}

// One participant's trials of a condition, as data_for gives them, and their test trials that count.
struct PersonData {
  std::string id;
  analysis::Data data;
  int tests = 0;
};

std::vector<PersonData> per_participant(const StudyTrials& trials, const Condition& k, core::Task task) {
  std::vector<PersonData> out;
  for (const auto& [person, mine] : trials.by_participant) {
    PersonData p{person, fit_data(mine, k, task), 0};
    for (const auto* t : mine) p.tests += counts_for(*t, k);
    out.push_back(std::move(p));
  }
  return out;
}

// Each participant's threshold with its interval (a smaller bootstrap: a fifth of the pooled
// one's samples, at least 20), under the pooled fit's family; then the group's mean, standard
// error and t interval (analysis::mean_with_t_interval).
void add_participants(const std::vector<PersonData>& people, const Condition& k, const Fitting& f, ConditionSummary& c) {
  analysis::FitOptions fo = f.fit;
  if (c.family) fo.family = *c.family;
  analysis::BootstrapOptions bo = f.bootstrap;
  bo.samples = std::max(20, bo.samples / 5);
  std::vector<double> thresholds;
  std::vector<std::string> left_out;
  for (const PersonData& person : people) {
    ConditionSummary::Participant p;
    p.id = person.id;
    p.n_trials = person.tests;
    const analysis::ThresholdSummary own = analysis::fitted_threshold(person.data, fo, bo);
    if (own.ok) {
      p.threshold = k.signed_value(own.threshold);
      const double lo = k.signed_value(own.ci[0]), hi = k.signed_value(own.ci[1]);
      p.threshold_ci = {std::min(lo, hi), std::max(lo, hi)};
    }
    p.note = own.message;
    bool at_bound = false;
    try {
      at_bound = own.ok && analysis::slope_at_bound(person.data, fo, own.fit);
    } catch (const std::invalid_argument&) {
    }
    p.flags = analysis::estimate_flags(own.ok ? own.threshold : NAN, own.ci, at_bound);
    if (own.ok && !own.fit.converged) p.flags.push_back("the fit did not converge");
    thresholds.push_back(p.flags.empty() ? p.threshold : NAN);
    if (!p.flags.empty()) left_out.push_back(p.id + " (" + join(p.flags) + ")");
    c.participants.push_back(p);
  }
  if (!left_out.empty()) c.notes.push_back("left out of the group mean: " + join(left_out));
  const analysis::MeanSummary m = analysis::mean_with_t_interval(thresholds);
  c.group_n = m.n;
  c.group_mean = m.mean;
  c.group_sem = m.sem;
  c.group_ci = m.ci;
}

// A condition's group fit as its comparisons need it: whom it was fitted to, with what.
struct GroupParts {
  std::vector<std::string> ids;
  std::vector<analysis::Data> data;
  analysis::FitOptions options;
  std::optional<analysis::GroupThreshold> group;
};

// The group threshold: one fit of every participant's trials in this condition (a shared
// sensitivity function, each participant's own criterion) with its jackknife interval.
GroupParts add_group_threshold(const std::vector<PersonData>& tested, const Condition& k, const Fitting& f, ConditionSummary& c) {
  GroupParts parts;
  std::vector<analysis::Data>& people = parts.data;
  for (const PersonData& person : tested)
    if (person.tests > 0) {
      people.push_back(person.data);
      parts.ids.push_back(person.id);
    }
  if (people.size() < 2) return parts;
  // Yes/no: the paper's line (Table 1's form, with its intercept) and no lapses: near the
  // threshold a lapse only mimics a shift of criterion, and a free one that the trials cannot
  // pin down would widen the interval for nothing. 2AFC: the pooled fit's choice of families.
  std::vector<core::Family> families = f.families;
  analysis::FitOptions options = f.fit;
  if (f.yes_no) {
    families = {core::Family::SignalDetectionLinear};
    options.lambda_max = options.lambda_min = 0;
  }
  parts.options = options;
  const analysis::GroupSummary summary = analysis::group_summary(people, options, families, f.bootstrap.target);
  if (!summary.ok) {
    c.notes.push_back("group fit: " + summary.message);
    add_flags("group", {"no estimate"}, c);
    return parts;
  }
  parts.group = summary.group;
  const analysis::GroupThreshold& g = summary.group;
  add_flags("group", analysis::estimate_flags(g.threshold, g.ci, false, tested_range(people)), c);
  c.group_family = g.fit.shared.family;
  c.group_threshold = k.signed_value(g.threshold);
  c.group_se = g.se;
  c.group_design_se = g.design_se;
  const double lo = k.signed_value(g.ci[0]), hi = k.signed_value(g.ci[1]);
  c.group_threshold_ci = {std::min(lo, hi), std::max(lo, hi)};
  return parts;
}

ConditionSummary summarise(const StudyTrials& trials, const analysis::Data& pooled, const StudyConfig& config, const Condition& k,
                           const Fitting& f, std::vector<analysis::Panel>& panels, GroupParts& group) {
  ConditionSummary c;
  c.id = k.id;
  c.error = std::string(stimulus::variety_name(k.variety));
  c.direction = std::string(stimulus::traits(k.variety).directions[k.sign > 0 ? 0 : 1]);
  c.render = std::string(core::render_name(k.render));
  c.unit = k.unit();
  c.zero = k.signed_value(0.0);
  const NoiseTrials noise = noise_trials(trials.all, k);  // none in 2AFC
  const analysis::Colour colour = condition_colour(static_cast<std::size_t>(&k - config.conditions.data()));
  std::optional<analysis::Panel> panel = add_pooled_fit(trials.all, pooled, k, f, noise, colour, c);
  c.catch_trials = noise.trials;
  if (noise.trials > 0) c.false_alarm_rate = static_cast<double>(noise.false_alarms) / noise.trials;
  if (stimulus::traits(k.variety).two_parts() && std::isfinite(c.threshold)) {
    const double h = c.threshold * k.composite_horizontal, v = c.threshold * k.composite_vertical;
    c.composite = ConditionSummary::Composite{h, v, analysis::composite_error(h, v)};
  }
  if (const auto p = paper_threshold(k, f.target.dprime(f.fit.task))) { c.paper = *p; c.has_paper = true; }
  if (observer_of(config, k).kind == ObserverKind::Paper && c.has_paper) {  // Table 2's threshold, scaled as the simulation scales it
    c.planted = k.signed_value(planted_scale(config, k) * std::abs(c.paper - c.zero));
    c.has_planted = true;
  }
  const std::vector<PersonData> people = per_participant(trials, k, f.fit.task);  // once, for both
  add_participants(people, k, f, c);
  group = add_group_threshold(people, k, f, c);
  if (config.rating() && f.yes_no) add_roc(trials.all, k, c);
  if (panel) {
    add_group_marker(*panel, k, c);
    in_table_terms(k, *panel);
    panels.push_back(std::move(*panel));
  }
  return c;
}


// The pairs the report compares, as condition indices: every two conditions that differ only in
// render mode (the human one first), then the config's pairs not among them.
std::vector<std::pair<std::size_t, std::size_t>> comparison_pairs(const StudyConfig& c) {
  std::vector<std::pair<std::size_t, std::size_t>> out;
  const auto& ks = c.conditions;
  for (std::size_t i = 0; i < ks.size(); ++i)
    for (std::size_t j = i + 1; j < ks.size(); ++j)
      if (ks[i].variety == ks[j].variety && ks[i].sign == ks[j].sign && ks[i].render != ks[j].render &&
          ks[i].composite_horizontal == ks[j].composite_horizontal && ks[i].composite_vertical == ks[j].composite_vertical)
        out.push_back(ks[i].render == Render::Human ? std::pair{i, j} : std::pair{j, i});
  const auto index = [&](const std::string& id) {
    return static_cast<std::size_t>(std::find_if(ks.begin(), ks.end(), [&](const Condition& k) { return k.id == id; }) - ks.begin());
  };
  for (const auto& [a, b] : c.comparisons) {
    const std::size_t i = index(a), j = index(b);
    if (std::none_of(out.begin(), out.end(), [&](const auto& p) { return (p.first == i && p.second == j) || (p.first == j && p.second == i); }))
      out.push_back({i, j});
  }
  return out;
}

// A condition's participants' thresholds as magnitudes, by id (NaN where flagged).
std::map<std::string, double> magnitudes_by_participant(const Condition& k, const ConditionSummary& c) {
  std::map<std::string, double> out;
  for (const auto& p : c.participants) out[p.id] = p.flags.empty() ? magnitude(k, p.threshold) : NAN;
  return out;
}

// Why each participant of either condition is left out of the paired test: "ID: A's estimate: flags".
std::vector<std::string> paired_left_out(const ConditionSummary& ca, const ConditionSummary& cb) {
  std::map<std::string, std::vector<std::string>> why;
  for (const ConditionSummary* c : {&ca, &cb})
    for (const auto& p : c->participants) {
      why[p.id];
      if (!p.flags.empty()) why[p.id].push_back(c->id + ": " + join(p.flags));
    }
  for (const ConditionSummary* c : {&ca, &cb})
    for (auto& [id, reasons] : why)
      if (std::none_of(c->participants.begin(), c->participants.end(), [&](const auto& p) { return p.id == id; }))
        reasons.push_back("not tested in " + c->id);
  std::vector<std::string> out;
  for (const auto& [id, reasons] : why)
    if (!reasons.empty()) out.push_back(id + ": " + join(reasons, "; "));
  return out;
}

// The group thresholds' ratio b / a with its jackknife interval over the participants of
// either (analysis::jackknife_ratio), and the likelihood-ratio test of equal thresholds.
void add_group_comparison(const GroupParts& a, const GroupParts& b, const Fitting& f, ComparisonSummary& s) {
  if (!a.group || !b.group) {
    s.note = "a condition has no group threshold";
    return;
  }
  // Each participant of either: (a, b) without them; one tested in a single condition leaves
  // the other's estimate whole. leave_one_out is empty (no jackknife) or one per id.
  std::map<std::string, std::array<double, 2>> without;
  std::vector<double> a_without, b_without;
  if (!a.group->leave_one_out.empty() && !b.group->leave_one_out.empty()) {
    const GroupParts* sides[2] = {&a, &b};
    for (int side = 0; side < 2; ++side)
      for (std::size_t i = 0; i < sides[side]->ids.size(); ++i)
        without.try_emplace(sides[side]->ids[i], std::array{a.group->threshold, b.group->threshold}).first->second[side] =
            sides[side]->group->leave_one_out[i];
    for (const auto& [id, pair] : without) {
      a_without.push_back(pair[0]);
      b_without.push_back(pair[1]);
    }
  }
  const analysis::ThresholdRatio r = analysis::jackknife_ratio(a.group->threshold, b.group->threshold, a_without, b_without);
  s.ratio = r.ratio;
  s.ratio_ci = r.ci;
  s.log_ratio = r.log_ratio;
  s.log_ratio_se = r.log_se;
  const analysis::EqualThresholdTest t = analysis::equal_threshold_test(a.data, *a.group, b.data, *b.group, a.options, f.bootstrap.target);
  s.p_threshold = t.p;
  if (!t.ok) s.note = t.message;
}

// One pair compared: the group thresholds' ratio and the test of equal thresholds
// (add_group_comparison), the likelihood-ratio test of one shared function and the paired test
// across participants (analysis::compare_thresholds); its panel into `panels`.
ComparisonSummary compare_pair(const analysis::Data& da, const analysis::Data& db, const Condition& ka, const Condition& kb,
                               const ConditionSummary& ca, const ConditionSummary& cb, const GroupParts& ga, const GroupParts& gb,
                               const Fitting& f, const ReportOptions& o, analysis::Colour colour_a, analysis::Colour colour_b,
                               std::vector<analysis::Panel>& panels) {
  ComparisonSummary s;
  s.a = ka.id;
  s.b = kb.id;
  s.threshold_a = ca.group_threshold;
  s.threshold_b = cb.group_threshold;
  analysis::ThresholdSummary ta, tb;
  ta.threshold = magnitude(ka, ca.threshold);
  ta.samples = ca.threshold_samples;
  tb.threshold = magnitude(kb, cb.threshold);
  tb.samples = cb.threshold_samples;
  analysis::ComparisonOptions co;
  co.samples = o.bootstrap;
  co.seed = core::mix_seed(o.seed + 0xC0);
  co.threads = o.threads;
  analysis::FitOptions fo = f.fit;  // the first condition's model for both
  if (ca.family) fo.family = *ca.family;
  const analysis::ThresholdComparison c = analysis::compare_thresholds(
      da, db, ta, tb, magnitudes_by_participant(ka, ca), magnitudes_by_participant(kb, cb), fo, co, o.seed);
  s.participants = c.participants;
  s.participants_left_out = c.left_out;
  s.left_out_why = paired_left_out(ca, cb);
  s.p_paired = c.p_paired;
  s.note = c.message;
  add_group_comparison(ga, gb, f, s);
  if (c.tested) {
    s.p_lr = c.lr.p_monte_carlo;
    s.p_lr_asymptotic = c.lr.p_asymptotic;
    panels.push_back(comparison_panel(da, db, c.lr, ca, cb, ka, kb, s, colour_a, colour_b));
  }
  return s;
}

// The first kTrackSessions sessions' staircases, as small multiples.
constexpr std::size_t kTrackSessions = 24;

// Every condition summarised (its fit panel into `fit_panels`) and every pair compared (into
// `comparison_panels`), each condition's pooled data gathered once for both.
void summarise_all(const StudyTrials& trials, const StudyConfig& config, const Fitting& f, const ReportOptions& o, Report& result,
                   std::vector<analysis::Panel>& fit_panels, std::vector<analysis::Panel>& comparison_panels) {
  std::vector<analysis::Data> pooled;
  std::vector<GroupParts> groups(config.conditions.size());
  for (std::size_t i = 0; i < config.conditions.size(); ++i) {
    pooled.push_back(fit_data(trials.all, config.conditions[i], config.task));
    result.conditions.push_back(summarise(trials, pooled.back(), config, config.conditions[i], f, fit_panels, groups[i]));
  }
  for (const auto& [i, j] : comparison_pairs(config))
    result.comparisons.push_back(compare_pair(pooled[i], pooled[j], config.conditions[i], config.conditions[j], result.conditions[i],
                                              result.conditions[j], groups[i], groups[j], f, o, condition_colour(i), condition_colour(j),
                                              comparison_panels));
}

}  // namespace

Report summarise_study(const fs::path& dir, const ReportOptions& o) {
  Report result;
  const std::vector<Session> sessions = read_sessions(dir, o, result.left_out);
  const StudyConfig& config = sessions.front().config;
  std::vector<analysis::Panel> unused;
  summarise_all(gather(sessions), config, fitting_for(config, o), o, result, unused, unused);
  result.sessions = session_summaries(sessions);
  return result;
}

namespace {

// The report's files written into `out` (a staging folder: write_report moves them into place).
void write_report_files(const std::vector<Session>& sessions, const fs::path& out, const ReportOptions& o, Report& result) {
  write_trials(sessions, out / "trials.csv");
  result.files.push_back("trials.csv");

  const StudyConfig& config = sessions.front().config;  // the study's conditions
  const Fitting f = fitting_for(config, o);
  const StudyTrials trials = gather(sessions);
  std::vector<analysis::Panel> fit_panels, comparison_panels;
  summarise_all(trials, config, f, o, result, fit_panels, comparison_panels);
  const std::vector<ConditionSummary>& rows = result.conditions;
  std::vector<analysis::Panel> tracks;
  for (std::size_t i = 0; i < std::min(sessions.size(), kTrackSessions); ++i) {
    std::vector<analysis::Panel> mine = track_panels(sessions[i].config, sessions[i].manifest.participant, sessions[i].trials, rows);
    tracks.insert(tracks.end(), mine.begin(), mine.end());
  }
  const int track_columns = std::max<int>(1, static_cast<int>(staircase_slots(config).size()));
  analysis::share_y_ranges(tracks, track_columns);
  std::vector<analysis::Panel> roc_panels;
  for (const ConditionSummary& c : rows)
    if (!c.roc.empty()) roc_panels.push_back(roc_panel(c));
  // The largest figure, the staircases, is drawn on a thread of its own while the others are.
  std::future<void> staircases = std::async(std::launch::async, [&] {
    if (!tracks.empty()) drawing().write_plot(tracks, out / "staircases.png", 300 * track_columns, 170, track_columns);
  });
  const auto plot = [&](const std::vector<analysis::Panel>& panels, const char* name, int width, int height, int columns) {
    if (panels.empty()) return;
    drawing().write_plot(panels, out / name, width, height, columns);
    result.files.push_back(name);
  };
  plot(fit_panels, "fits.png", 900, 460, 1);
  plot(comparison_panels, "comparisons.png", 900, 480, 1);
  plot(roc_panels, "roc.png", 900, 460, 1);
  staircases.get();
  if (!tracks.empty()) result.files.push_back("staircases.png");

  ReportFacts facts;
  facts.target = f.target;
  facts.monte_carlo_samples = o.bootstrap;
  for (const auto& [id, mine] : trials.by_participant) facts.participants.push_back(id);
  facts.sessions = static_cast<int>(sessions.size());
  facts.track_sessions = static_cast<int>(std::min(sessions.size(), kTrackSessions));
  facts.plots = {!fit_panels.empty(), !comparison_panels.empty(), !tracks.empty()};
  result.sessions = session_summaries(sessions);
  core::write_file_atomically(out / "report.json", report_json(result, facts, config).dump(2) + "\n");
  result.files.push_back("report.json");
  core::write_file_atomically(out / "report.md", report_markdown(result, facts, config));
  result.files.push_back("report.md");
}

// Moves the staged files into `out`, each by one rename, and removes the staging folder.
void install_report(const fs::path& staging, const fs::path& out, const std::vector<std::string>& files) {
  for (const std::string& name : files) {
    std::error_code ec;
    fs::rename(staging / name, out / name, ec);
    if (ec) throw std::runtime_error((out / name).string() + ": cannot be written (" + ec.message() + ")");
  }
  std::error_code ec;
  fs::remove(staging, ec);
}

}  // namespace

Report write_report(const fs::path& dir, const fs::path& out, const ReportOptions& o) {
  Report result;
  std::error_code ec;
  for (const char* name : {"report.md", "report.json"})
    if (!o.overwrite && fs::exists(out / name, ec))
      throw std::runtime_error((out / name).string() + ": a report is there already; --overwrite replaces it, or give another --out");
  const DrawingPreload drawing_loads;  // while the sessions are read and fitted
  const std::vector<Session> sessions = read_sessions(dir, o, result.left_out);
  const bool made = !fs::exists(out, ec);
  fs::create_directories(out, ec);
  if (ec) throw std::runtime_error(out.string() + ": cannot create (" + ec.message() + ")");
  // Every file is written into a staging folder first: a report that fails half-way (a full
  // disk, a fit that throws) leaves no part of itself in `out`.
  const fs::path staging = out / (".report-partial-" + std::to_string(::getpid()));
  try {
    fs::create_directory(staging);
    write_report_files(sessions, staging, o, result);
    install_report(staging, out, result.files);
  } catch (...) {
    fs::remove_all(staging, ec);
    if (made) fs::remove(out, ec);  // only if empty
    throw;
  }
  return result;
}

}  // namespace ballistic::experiment
