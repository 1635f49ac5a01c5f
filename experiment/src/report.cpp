#include "ballistic/experiment/report.h"

#include <algorithm>
#include <cmath>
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
#include "formatting.h"

namespace ballistic::experiment {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using Trials = std::vector<const logging::TrialRecord*>;

struct Session {
  logging::Manifest manifest;
  StudyConfig config;
  std::vector<logging::TrialRecord> trials;
};

// Every session (a folder with manifest.json) under `dir`, verified; with force, a session that
// does not verify gives the records that do, and `left_out` says what it lost.
// The sessions to report: complete ones (and unfinished ones with include_incomplete); a
// damaged one stops the report unless forced. What is not used whole goes into left_out.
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

// Every session's trials, all together and per participant (in id order), gathered once.
struct StudyTrials {
  Trials all;
  std::map<std::string, Trials> by_participant;
};

StudyTrials gather(const std::vector<Session>& sessions) {
  StudyTrials t;
  for (const Session& s : sessions) {
    Trials& mine = t.by_participant[s.manifest.participant];
    for (const auto& r : s.trials) {
      t.all.push_back(&r);
      mine.push_back(&r);
    }
  }
  return t;
}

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

// Table 1's form: d' in three bins of level (terciles of the tested levels), regressed through
// the origin; false alarms from the catch trials (yes/no).
void add_sensitivity_line(const Trials& all, const Condition& k, bool yes_no, const NoiseTrials& noise, ConditionSummary& c) {
  std::vector<std::pair<double, bool>> tests;
  for (const auto* t : all)
    if (counts_for(*t, k)) tests.push_back({t->level, t->positive});
  std::sort(tests.begin(), tests.end());
  std::vector<double> e, dp;
  for (int bin = 0; bin < 3 && tests.size() >= 9; ++bin) {
    const std::size_t a = tests.size() * bin / 3, z = tests.size() * (bin + 1) / 3;
    double sum = 0, hits = 0;
    for (std::size_t i = a; i < z; ++i) { sum += tests[i].first; hits += tests[i].second; }
    const double n = static_cast<double>(z - a);
    e.push_back(sum / n);
    dp.push_back(yes_no ? analysis::dprime_yes_no(hits, n, noise.false_alarms, std::max(noise.trials, 1))
                        : analysis::dprime_2afc(std::clamp((hits + 0.5) / (n + 1), 0.01, 0.99)));
  }
  if (e.empty()) return;
  const analysis::Line line = analysis::regression_with_origin(e, dp);
  c.line_intercept = line.intercept;
  c.line_slope = line.slope;
}

// With ratings: the condition's test trials in three bands of level (terciles, as the Table 1
// line), each band's binormal rating ROC against the catch trials of its render mode.
void add_roc(const Trials& all, const Condition& k, ConditionSummary& c) {
  std::vector<const logging::TrialRecord*> tests;
  analysis::RatingData noise;
  for (const auto* t : all) {
    if (t->rating < 0 || t->rating > 9) continue;
    if (counts_for(*t, k)) tests.push_back(t);
    if (is_noise_for(*t, k)) {
      noise.noise[t->rating] += 1;
      noise.noise_n += 1;
      noise.noise_yes += t->positive;
    }
  }
  if (tests.size() < 30 || noise.noise_n < 10) return;
  std::sort(tests.begin(), tests.end(), [](const auto* a, const auto* b) { return a->level < b->level; });
  for (int band = 0; band < 3; ++band) {
    analysis::RatingData d = noise;
    ConditionSummary::RocBand r;
    const std::size_t from = tests.size() * band / 3, to = tests.size() * (band + 1) / 3;
    double sum = 0;
    for (std::size_t i = from; i < to; ++i) {
      d.signal[tests[i]->rating] += 1;
      d.signal_n += 1;
      d.signal_yes += tests[i]->positive;
      sum += tests[i]->level;
    }
    r.trials = static_cast<int>(to - from);
    r.level = sum / r.trials;
    const analysis::RocFit fit = analysis::sensitivity_from_ratings(d);
    r.dprime = fit.d_a;
    r.dprime_se = fit.d_a_se;
    r.from_ratings = fit.from_ratings;
    r.mu = fit.mu;
    r.sigma = fit.sigma;
    r.yes_no_dprime = analysis::dprime_yes_no(d.signal_yes, d.signal_n, d.noise_yes, d.noise_n);
    double hits = 0, fas = 0;
    for (int rating = 0; rating < 10; ++rating) {
      hits += d.signal[rating];
      fas += d.noise[rating];
      r.hit[rating] = hits / d.signal_n;
      r.false_alarm[rating] = fas / d.noise_n;
    }
    c.roc.push_back(r);
  }
}

// The condition's rating ROCs in one panel: each band's points and its fitted binormal curve.
analysis::Panel roc_panel(const ConditionSummary& c) {
  analysis::Panel p;
  p.title = c.id + ": rating ROC by level";
  p.x_label = "P(rating <= r | no error)";
  p.y_label = "P(rating <= r | error)";
  const analysis::Colour colours[] = {analysis::kGrey, analysis::kBlue, analysis::kGreen};
  for (std::size_t b = 0; b < c.roc.size(); ++b) {
    const auto& r = c.roc[b];
    analysis::Series points;
    points.style = analysis::Series::Style::Points;
    points.colour = colours[b % 3];
    points.label = format("|E| %.2f: d' %.2f", r.level, r.dprime);
    points.x.assign(r.false_alarm.begin(), r.false_alarm.end() - 1);  // the last point is (1, 1)
    points.y.assign(r.hit.begin(), r.hit.end() - 1);
    analysis::Series curve;
    curve.colour = colours[b % 3];
    for (int i = 1; i < 100; ++i) {
      const double fa = i / 100.0;
      curve.x.push_back(fa);
      curve.y.push_back(core::normal_cdf((r.mu + core::normal_quantile(fa)) / r.sigma));
    }
    p.series.push_back(std::move(points));
    p.series.push_back(std::move(curve));
  }
  p.y_from_zero = true;
  return p;
}

struct Fitting {
  analysis::FitOptions fit;
  analysis::BootstrapOptions bootstrap;
  bool yes_no = true;
  std::vector<core::Family> families;  // the models a condition's pooled fit chooses among
};

Fitting fitting_for(const StudyConfig& config, const ReportOptions& o) {
  Fitting f;
  f.yes_no = config.task == core::Task::YesNo;
  f.fit.family = core::Family::SignalDetection;
  f.fit.task = config.task;
  f.bootstrap.samples = o.bootstrap;
  f.bootstrap.seed = o.seed;
  f.bootstrap.threads = o.threads;
  f.bootstrap.target = analysis::Target::dprime(o.target_dprime.value_or(config.target_dprime));
  // Cumulative normal and logistic are not among them: in yes/no they explain the catch trials'
  // false alarms by their own lower tail instead of a guess rate, which makes their d' nonsense.
  f.families = {core::Family::SignalDetection, core::Family::SignalDetectionLinear, core::Family::Weibull};
  return f;
}

// The pooled fit of one condition with its bootstrap interval; its plot panel, if it fits.
std::optional<analysis::Panel> add_pooled_fit(const Trials& all, const analysis::Data& d, const Condition& k, const Fitting& f,
                                              const NoiseTrials& noise, ConditionSummary& c) {
  for (const auto* t : all) c.n_trials += counts_for(*t, k);
  analysis::FitResult fit;
  try {
    fit = analysis::fit_best(d, f.fit, f.families, &f.bootstrap.target);
  } catch (const std::exception&) {
    c.threshold = NAN;  // no model fits these data and reaches the target
    return std::nullopt;
  }
  c.family = fit.family;
  const double level = analysis::threshold(fit, f.bootstrap.target);
  c.threshold = k.signed_value(level);
  c.threshold_ci = {NAN, NAN};
  std::array<double, 2> ci{level, level};
  try {
    analysis::FitOptions chosen = f.fit;
    chosen.family = fit.family;
    const analysis::BootstrapResult b = analysis::bootstrap(d, chosen, fit, f.bootstrap);
    const double lo = k.signed_value(b.threshold_ci[0]), hi = k.signed_value(b.threshold_ci[1]);
    c.threshold_ci = {std::min(lo, hi), std::max(lo, hi)};
    c.threshold_samples = b.threshold_samples;
    ci = b.threshold_ci;
  } catch (const std::exception&) {
    // too few refits reach the target: the threshold stands without an interval
  }
  analysis::Panel p = analysis::psychometric_panel(d, fit, level, ci, "|error| (" + c.unit + ")");
  p.title = k.id + ": " + p.title;
  add_sensitivity_line(all, k, f.yes_no, noise, c);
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
// error and t interval.
void add_participants(const std::vector<PersonData>& people, const Condition& k, const Fitting& f, ConditionSummary& c) {
  analysis::FitOptions fo = f.fit;
  if (c.family) fo.family = *c.family;
  analysis::BootstrapOptions bo = f.bootstrap;
  bo.samples = std::max(20, bo.samples / 5);
  std::vector<double> finite;
  for (const PersonData& person : people) {
    ConditionSummary::Participant p;
    p.id = person.id;
    p.n_trials = person.tests;
    try {
      const analysis::Data& d = person.data;
      const analysis::FitResult fit = analysis::fit(d, fo);
      p.threshold = k.signed_value(analysis::threshold(fit, f.bootstrap.target));
      const analysis::BootstrapResult b = analysis::bootstrap(d, fo, fit, bo);
      const double lo = k.signed_value(b.threshold_ci[0]), hi = k.signed_value(b.threshold_ci[1]);
      p.threshold_ci = {std::min(lo, hi), std::max(lo, hi)};
    } catch (const std::exception&) {
      // too few trials to fit, or a fit that never reaches the target: NaN
    }
    if (std::isfinite(p.threshold)) finite.push_back(p.threshold);
    c.participants.push_back(p);
  }
  c.group_n = static_cast<int>(finite.size());
  if (c.group_n < 2) return;
  double mean = 0, ss = 0;
  for (double t : finite) mean += t;
  mean /= c.group_n;
  for (double t : finite) ss += (t - mean) * (t - mean);
  c.group_mean = mean;
  c.group_sem = std::sqrt(ss / (c.group_n - 1) / c.group_n);
  const double t975 = core::student_t_quantile(0.975, c.group_n - 1);
  c.group_ci = {mean - t975 * c.group_sem, mean + t975 * c.group_sem};
}

// The group threshold: one fit of every participant's trials in this condition (a shared
// sensitivity function, each participant's own criterion) with its jackknife interval.
void add_group_threshold(const std::vector<PersonData>& tested, const Condition& k, const Fitting& f, ConditionSummary& c) {
  std::vector<analysis::Data> people;
  for (const PersonData& person : tested)
    if (person.tests > 0) people.push_back(person.data);
  if (people.size() < 2) return;
  // Yes/no: the paper's line (Table 1's form, with its intercept) and no lapses: near the
  // threshold a lapse only mimics a shift of criterion, and a free one that the trials cannot
  // pin down would widen the interval for nothing. 2AFC: the pooled fit's choice of families.
  std::vector<core::Family> families = f.families;
  analysis::FitOptions options = f.fit;
  if (f.yes_no) {
    families = {core::Family::SignalDetectionLinear};
    options.lambda_max = options.lambda_min = 0;
  }
  try {
    const analysis::GroupThreshold g = analysis::group_threshold(people, options, families, f.bootstrap.target);
    c.group_family = g.fit.shared.family;
    c.group_threshold = k.signed_value(g.threshold);
    c.group_se = g.se;
    c.group_design_se = g.design_se;
    const double lo = k.signed_value(g.ci[0]), hi = k.signed_value(g.ci[1]);
    c.group_threshold_ci = {std::min(lo, hi), std::max(lo, hi)};
  } catch (const std::exception&) {
    // no family fits the group and reaches the target: NaN
  }
}

// A signed value (Table 2's terms) as the condition's level, a magnitude.
double magnitude(const Condition& k, double signed_value) { return std::abs(signed_value - k.signed_value(0.0)); }

// The group threshold and its interval on the condition's fit panel, in green below the pooled one.
void add_group_marker(analysis::Panel& p, const Condition& k, const ConditionSummary& c) {
  if (!std::isfinite(c.group_threshold) || p.markers.empty()) return;
  analysis::Marker m;
  m.kind = analysis::Marker::Kind::Interval;
  m.colour = analysis::kGreen;
  m.value = magnitude(k, c.group_threshold);
  const double lo = magnitude(k, c.group_threshold_ci[0]), hi = magnitude(k, c.group_threshold_ci[1]);
  m.low = std::isfinite(lo) ? std::min(lo, hi) : m.value;
  m.high = std::isfinite(hi) ? std::max(lo, hi) : m.value;
  m.at = p.markers.front().at - 0.05;
  m.label = format("group threshold %.3g [%.3g, %.3g]", m.value, m.low, m.high);
  p.markers.front().label = "pooled " + p.markers.front().label;
  p.markers.push_back(m);
}

ConditionSummary summarise(const StudyTrials& trials, const analysis::Data& pooled, const StudyConfig& config, const Condition& k,
                           const Fitting& f, std::vector<analysis::Panel>& panels) {
  ConditionSummary c;
  c.id = k.id;
  c.error = std::string(stimulus::variety_name(k.variety));
  c.direction = std::string(stimulus::traits(k.variety).directions[k.sign > 0 ? 0 : 1]);
  c.render = std::string(core::render_name(k.render));
  c.unit = k.unit();
  c.zero = k.signed_value(0.0);
  const NoiseTrials noise = noise_trials(trials.all, k);  // none in 2AFC
  std::optional<analysis::Panel> panel = add_pooled_fit(trials.all, pooled, k, f, noise, c);
  c.catch_trials = noise.trials;
  if (noise.trials > 0) c.false_alarm_rate = static_cast<double>(noise.false_alarms) / noise.trials;
  if (stimulus::traits(k.variety).two_parts() && std::isfinite(c.threshold)) {
    const double h = c.threshold * k.composite_horizontal, v = c.threshold * k.composite_vertical;
    c.composite = ConditionSummary::Composite{h, v, analysis::composite_error(h, v)};
  }
  if (const auto p = paper_threshold(k, f.bootstrap.target.value)) { c.paper = *p; c.has_paper = true; }
  if (observer_of(config, k).kind == ObserverKind::Paper && c.has_paper) {  // Table 2's threshold, scaled as the simulation scales it
    c.planted = k.signed_value(planted_scale(config, k) * std::abs(c.paper - c.zero));
    c.has_planted = true;
  }
  const std::vector<PersonData> people = per_participant(trials, k, f.fit.task);  // once, for both
  add_participants(people, k, f, c);
  add_group_threshold(people, k, f, c);
  if (config.rating() && f.yes_no) add_roc(trials.all, k, c);
  if (panel) {
    add_group_marker(*panel, k, c);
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

// Both conditions' fitted functions over their data in one panel (a in blue, b in green).
analysis::Panel comparison_panel(const analysis::Data& da, const analysis::Data& db, const analysis::ComparisonResult& r,
                                 const ConditionSummary& ca, const ConditionSummary& cb, const Condition& ka, const Condition& kb,
                                 const ComparisonSummary& s) {
  const auto panel = [](const analysis::Data& d, const analysis::FitResult& fit, const ConditionSummary& c, const Condition& k) {
    const double lo = magnitude(k, c.threshold_ci[0]), hi = magnitude(k, c.threshold_ci[1]);
    return analysis::psychometric_panel(d, fit, magnitude(k, c.threshold), {std::min(lo, hi), std::max(lo, hi)}, "|error| (" + c.unit + ")");
  };
  analysis::Panel p = panel(da, r.a, ca, ka);
  for (auto& series : p.series) series.label = ka.id + " " + series.label;
  for (auto& m : p.markers) m.label = ka.id + " " + m.label;
  analysis::Panel q = panel(db, r.b, cb, kb);
  for (auto& series : q.series) { series.label = kb.id + " " + series.label; series.colour = analysis::kGreen; }
  for (auto& m : q.markers) { m.label = kb.id + " " + m.label; m.colour = analysis::kGreen; }
  p.series.insert(p.series.end(), q.series.begin(), q.series.end());
  p.markers.insert(p.markers.end(), q.markers.begin(), q.markers.end());
  char title[160];
  std::snprintf(title, sizeof title, "%s vs %s: threshold ratio %.2f, p (LR) = %.3g", ka.id.c_str(), kb.id.c_str(), s.ratio, s.p_lr);
  p.title = title;
  return p;
}

// One pair compared: thresholds and their ratio with its interval, the likelihood-ratio test of
// one shared function, and the paired test across participants; its panel into `panels`.
ComparisonSummary compare_pair(const analysis::Data& da, const analysis::Data& db, const Condition& ka, const Condition& kb,
                               const ConditionSummary& ca, const ConditionSummary& cb, const Fitting& f, const ReportOptions& o,
                               std::vector<analysis::Panel>& panels) {
  ComparisonSummary s;
  s.a = ka.id;
  s.b = kb.id;
  s.threshold_a = ca.threshold;
  s.threshold_b = cb.threshold;
  s.ratio = magnitude(kb, cb.threshold) / magnitude(ka, ca.threshold);
  std::vector<double> ratios;
  for (std::size_t i = 0; i < std::min(ca.threshold_samples.size(), cb.threshold_samples.size()); ++i)
    ratios.push_back(cb.threshold_samples[i] / ca.threshold_samples[i]);
  s.ratio_ci = analysis::percentile_interval(std::move(ratios));
  try {
    analysis::ComparisonOptions co;
    co.samples = o.bootstrap;
    co.seed = core::mix_seed(o.seed + 0xC0);
    co.threads = o.threads;
    analysis::FitOptions fo = f.fit;  // the first condition's model for both
    if (ca.family) fo.family = *ca.family;
    const analysis::ComparisonResult r = analysis::compare_conditions(da, db, fo, co);
    s.p_lr = r.p_monte_carlo;
    s.p_lr_asymptotic = r.p_asymptotic;
    panels.push_back(comparison_panel(da, db, r, ca, cb, ka, kb, s));
  } catch (const std::exception&) {
    // a condition too thin to fit: no test
  }
  std::map<std::string, double> mine;
  for (const auto& p : ca.participants) mine[p.id] = magnitude(ka, p.threshold);
  std::vector<double> log_ratios;
  for (const auto& p : cb.participants) {
    const auto it = mine.find(p.id);
    const double b = magnitude(kb, p.threshold);
    if (it != mine.end() && it->second > 0 && b > 0 && std::isfinite(it->second) && std::isfinite(b)) log_ratios.push_back(std::log(b / it->second));
  }
  s.participants = static_cast<int>(log_ratios.size());
  if (s.participants >= 2) s.p_paired = analysis::sign_flip_p(log_ratios, o.seed);
  return s;
}

json comparison_json(const ComparisonSummary& s) {
  return {{"a", s.a}, {"b", s.b}, {"threshold_a", number_or_null(s.threshold_a)}, {"threshold_b", number_or_null(s.threshold_b)},
          {"ratio", number_or_null(s.ratio)}, {"ratio_ci", {number_or_null(s.ratio_ci[0]), number_or_null(s.ratio_ci[1])}},
          {"p_lr", number_or_null(s.p_lr)}, {"p_lr_asymptotic", number_or_null(s.p_lr_asymptotic)},
          {"p_paired", number_or_null(s.p_paired)}, {"participants", s.participants}};
}

std::string comparisons_table(const std::vector<ComparisonSummary>& rows) {
  if (rows.empty()) return "";
  std::string md = "\n## Comparisons\n\nThe ratio is b's threshold over a's (as magnitudes), its interval from the two bootstraps. "
                   "p (LR): the likelihood-ratio test of one psychometric function for both conditions against one each, on "
                   "every trial (Monte Carlo). p (paired): the sign-flip test of the participants' log threshold ratios.\n\n"
                   "| a | b | threshold a | threshold b | ratio | 95 % interval | p (LR) | p (paired) | participants |\n"
                   "|---|---|---|---|---|---|---|---|---|\n";
  for (const ComparisonSummary& s : rows)
    md += "| " + s.a + " | " + s.b + " | " + format("%.3f", s.threshold_a) + " | " + format("%.3f", s.threshold_b) + " | " +
          format("%.2f", s.ratio) + " | [" + format("%.2f", s.ratio_ci[0]) + ", " + format("%.2f", s.ratio_ci[1]) + "] | " +
          format("%.3g", s.p_lr) + " | " + format("%.3g", s.p_paired) + " | " + std::to_string(s.participants) + " |\n";
  return md;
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
                  {"threshold_ci", {number_or_null(p.threshold_ci[0]), number_or_null(p.threshold_ci[1])}}, {"n_trials", p.n_trials}});
  return {{"id", c.id},
          {"error", c.error},
          {"direction", c.direction},
          {"render", c.render},
          {"unit", c.unit},
          {"threshold", number_or_null(c.threshold)},
          {"threshold_ci", json::array({number_or_null(c.threshold_ci[0]), number_or_null(c.threshold_ci[1])})},
          {"pooled", number_or_null(c.threshold)},
          {"family", model_name(c.family, "")},
          {"group_mean", number_or_null(c.group_mean)},
          {"group_sem", number_or_null(c.group_sem)},
          {"group_ci", {number_or_null(c.group_ci[0]), number_or_null(c.group_ci[1])}},
          {"group_n", c.group_n},
          {"group_threshold", number_or_null(c.group_threshold)},
          {"group_threshold_ci", {number_or_null(c.group_threshold_ci[0]), number_or_null(c.group_threshold_ci[1])}},
          {"group_se", number_or_null(c.group_se)},
          {"group_design_se", number_or_null(c.group_design_se)},
          {"group_family", model_name(c.group_family, "")},
          {"n_trials", c.n_trials},
          {"catch_trials", c.catch_trials},
          {"false_alarm_rate", number_or_null(c.false_alarm_rate)},
          {"paper", c.has_paper ? json(c.paper) : json(nullptr)},
          {"planted", c.has_planted ? json(c.planted) : json(nullptr)},
          {"sensitivity_line", {{"intercept", c.line_intercept}, {"slope", c.line_slope}}},
          {"composite", c.composite ? json{{"horizontal", c.composite->horizontal}, {"vertical", c.composite->vertical},
                                           {"eq8", c.composite->eq8}}
                                    : json(nullptr)},
          {"per_participant", pj},
          {"roc", roc_json(c)}};
}

// Every staircase of a session as a compact panel (small multiples: one row per session, one
// column per staircase of the config), replayed through its staircase so that the reversals are
// the staircase's own, with the condition's group threshold as a green line.
std::vector<analysis::Panel> track_panels(const Session& s, const std::vector<ConditionSummary>& rows) {
  const std::vector<StaircaseSlot> slots = staircase_slots(s.config);
  std::vector<std::vector<staircase::Trial>> by_stair(slots.size());
  for (const auto& t : s.trials)
    if (t.kind == core::TrialKind::Test && t.staircase >= 0 && t.staircase < static_cast<int>(slots.size()) && !t.put_back)
      by_stair[t.staircase].push_back({t.level, t.positive});
  std::vector<analysis::Panel> panels;
  for (std::size_t stair = 0; stair < slots.size(); ++stair) {
    const std::vector<staircase::Trial>& history = by_stair[stair];
    const Condition& k = s.config.conditions[slots[stair].condition];
    std::vector<double> levels;
    std::vector<bool> positive;
    for (const staircase::Trial& t : history) { levels.push_back(t.level); positive.push_back(t.positive); }
    std::vector<int> reversals;  // none marked for a log that its config does not replay (a forced resume)
    try {
      if (const auto* config = std::get_if<staircase::StaircaseConfig>(&slots[stair].config))  // QUEST+ has no reversals
        reversals = staircase::Staircase::replay(*config, history).reversal_trials();
    } catch (const std::invalid_argument&) {
    }
    analysis::Panel p = analysis::staircase_panel(levels, positive, reversals, "level (" + std::string(k.unit()) + ")");
    const bool several = std::count_if(slots.begin(), slots.end(), [&](const StaircaseSlot& o) { return o.condition == slots[stair].condition; }) > 1;
    p.title = k.id + (several ? " #" + std::to_string(stair) : std::string()) + "  " + s.manifest.participant;
    const auto row = std::find_if(rows.begin(), rows.end(), [&](const ConditionSummary& c) { return c.id == k.id; });
    if (row != rows.end() && std::isfinite(row->group_threshold)) {
      analysis::Marker m;
      m.kind = analysis::Marker::Kind::Horizontal;
      m.value = magnitude(k, row->group_threshold);
      m.colour = analysis::kGreen;
      p.markers.push_back(m);
    }
    panels.push_back(std::move(p));
  }
  return panels;
}

// The first kTrackSessions sessions' staircases, as small multiples.
constexpr std::size_t kTrackSessions = 24;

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

std::string participants_table(const std::vector<ConditionSummary>& rows, const std::map<std::string, Trials>& people) {
  std::string md = "\n## Per participant\n\n| condition |";
  for (const auto& [p, trials] : people) md += " " + p + " |";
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

// Every condition summarised (its fit panel into `fit_panels`) and every pair compared (into
// `comparison_panels`), each condition's pooled data gathered once for both.
void summarise_all(const StudyTrials& trials, const StudyConfig& config, const Fitting& f, const ReportOptions& o, Report& result,
                   std::vector<analysis::Panel>& fit_panels, std::vector<analysis::Panel>& comparison_panels) {
  std::vector<analysis::Data> pooled;
  for (const Condition& k : config.conditions) {
    pooled.push_back(fit_data(trials.all, k, config.task));
    result.conditions.push_back(summarise(trials, pooled.back(), config, k, f, fit_panels));
  }
  for (const auto& [i, j] : comparison_pairs(config))
    result.comparisons.push_back(compare_pair(pooled[i], pooled[j], config.conditions[i], config.conditions[j], result.conditions[i],
                                              result.conditions[j], f, o, comparison_panels));
}

}  // namespace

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

Report summarise_study(const fs::path& dir, const ReportOptions& o) {
  Report result;
  const std::vector<Session> sessions = read_sessions(dir, o, result.left_out);
  const StudyConfig& config = sessions.front().config;
  std::vector<analysis::Panel> unused;
  summarise_all(gather(sessions), config, fitting_for(config, o), o, result, unused, unused);
  result.sessions = session_summaries(sessions);
  return result;
}

Report write_report(const fs::path& dir, const fs::path& out, const ReportOptions& o) {
  Report result;
  const std::vector<Session> sessions = read_sessions(dir, o, result.left_out);
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw std::runtime_error(out.string() + ": cannot create (" + ec.message() + ")");
  write_trials(sessions, out / "trials.csv");
  result.files.push_back("trials.csv");

  const StudyConfig& config = sessions.front().config;  // the study's conditions
  const Fitting f = fitting_for(config, o);
  const StudyTrials trials = gather(sessions);
  std::vector<analysis::Panel> fit_panels, comparison_panels;
  summarise_all(trials, config, f, o, result, fit_panels, comparison_panels);
  const std::vector<ConditionSummary>& rows = result.conditions;
  json conditions = json::array(), comparisons = json::array();
  for (const ConditionSummary& c : rows) conditions.push_back(condition_json(c));
  for (const ComparisonSummary& c : result.comparisons) comparisons.push_back(comparison_json(c));
  std::vector<analysis::Panel> tracks;
  for (std::size_t i = 0; i < std::min(sessions.size(), kTrackSessions); ++i) {
    std::vector<analysis::Panel> mine = track_panels(sessions[i], rows);
    tracks.insert(tracks.end(), mine.begin(), mine.end());
  }
  const int track_columns = std::max<int>(1, static_cast<int>(staircase_slots(config).size()));
  analysis::share_y_ranges(tracks, track_columns);
  std::vector<analysis::Panel> roc_panels;
  for (const ConditionSummary& c : rows)
    if (!c.roc.empty()) roc_panels.push_back(roc_panel(c));
  const auto plot = [&](const std::vector<analysis::Panel>& panels, const char* name, int width, int height, int columns) {
    if (panels.empty()) return;
    drawing().write_plot(panels, out / name, width, height, columns);
    result.files.push_back(name);
  };
  plot(fit_panels, "fits.png", 900, 460, 1);
  plot(comparison_panels, "comparisons.png", 900, 480, 1);
  plot(roc_panels, "roc.png", 900, 460, 1);
  plot(tracks, "staircases.png", 300 * track_columns, 170, track_columns);

  const auto& people = trials.by_participant;
  result.sessions = session_summaries(sessions);
  json left = json::array();
  for (const LeftOut& l : result.left_out)
    left.push_back({{"session", l.session}, {"problem", l.problem}, {"records_used", l.used}, {"left_out", l.dropped}});
  const json report{{"study", config.name},
                    {"task", core::task_name(config.task)},
                    {"target_dprime", f.bootstrap.target.value},
                    {"participants", people.size()},
                    {"sessions", sessions.size()},
                    {"conditions", conditions},
                    {"comparisons", comparisons},
                    {"by_session", sessions_json(result.sessions)},
                    {"left_out", left}};
  core::write_file_atomically(out / "report.json", report.dump(2) + "\n");
  result.files.push_back("report.json");
  std::ostringstream md;
  md << "# " << config.name << ": thresholds at d' = " << f.bootstrap.target.value << "\n\n";
  md << people.size() << " participants, " << sessions.size() << " sessions, task " << (f.yes_no ? "yes/no" : "2AFC") << ".\n\n";
  md << thresholds_table(rows) << recovery_table(rows) << sensitivity_table(rows, config) << false_alarm_table(rows) << composite_table(rows) << participants_table(rows, people) << roc_table(rows) << comparisons_table(result.comparisons)
     << (comparison_panels.empty() ? "" : "\n![comparisons](comparisons.png)\n") << sessions_table(result.sessions)
     << left_out_section(result.left_out);
  md << "\n## Plots\n\n";
  if (!fit_panels.empty())
    md << "Each condition's pooled fit over its trials (binned by level; area: trials), with the pooled threshold (red) and the "
          "group threshold (green) and their 95 % intervals:\n\n![fits](fits.png)\n\n";
  if (!tracks.empty())
    md << "Every participant's staircases (a row per session"
       << (sessions.size() > kTrackSessions ? ", the first " + std::to_string(kTrackSessions) : std::string())
       << "; a column per staircase): filled, a positive answer; ring, a negative one; red rings, reversals; green, the group "
          "threshold.\n\n![staircases](staircases.png)\n\n";
  md << "All trials: `trials.csv`.\n";
  core::write_file_atomically(out / "report.md", md.str());
  result.files.push_back("report.md");
  return result;
}

}  // namespace ballistic::experiment
