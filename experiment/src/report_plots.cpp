#include "report_parts.h"

#include <algorithm>
#include <cmath>

#include "ballistic/core/normal.h"
#include "formatting.h"

namespace ballistic::experiment {

analysis::Colour condition_colour(std::size_t i) {
  static constexpr analysis::Colour kPalette[] = {{0.12f, 0.35f, 0.75f}, {0.9f, 0.55f, 0.05f}, {0.5f, 0.25f, 0.65f},
                                                  {0.05f, 0.6f, 0.65f}, {0.55f, 0.35f, 0.2f}, {0.85f, 0.35f, 0.6f}};
  return kPalette[i % std::size(kPalette)];
}

std::string level_axis_label(const Condition& k) {
  if (k.variety == stimulus::ErrorVariety::Gravity) return "|G' - (-9.8)| (m/s^2)";
  return "|error| (" + std::string(k.unit()) + ")";
}

void in_table_terms(const Condition& k, analysis::Panel& p) {
  if (k.variety != stimulus::ErrorVariety::Gravity) return;
  p.x_label = "G', the flight's gravitational constant (m/s^2)";
  for (analysis::Series& s : p.series)
    for (double& x : s.x) x = k.signed_value(x);
  for (analysis::Marker& m : p.markers) {
    if (m.kind == analysis::Marker::Kind::Horizontal) continue;
    m.value = k.signed_value(m.value);
    const double lo = k.signed_value(m.low), hi = k.signed_value(m.high);
    m.low = std::min(lo, hi);
    m.high = std::max(lo, hi);
    const std::size_t at = m.label.find("threshold ");  // "[pooled |group ]threshold V [L, H]": the numbers again, as G'
    if (m.kind == analysis::Marker::Kind::Interval && at != std::string::npos)
      m.label = m.label.substr(0, at) + format("threshold %.3g [%.3g, %.3g]", m.value, m.low, m.high);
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
  analysis::Series chance;  // where ratings tell errors from none no better than chance
  chance.colour = analysis::kGrey;
  chance.label = "chance";
  chance.x = {0.0, 1.0};
  chance.y = {0.0, 1.0};
  p.series.push_back(std::move(chance));
  p.y_from_zero = true;
  return p;
}


// The group threshold and its interval on the condition's fit panel, in green below the pooled one.
void add_group_marker(analysis::Panel& p, const Condition& k, const ConditionSummary& c) {
  if (!std::isfinite(c.group_threshold) || p.markers.empty()) return;
  analysis::Marker m;
  m.kind = analysis::Marker::Kind::Interval;
  m.colour = analysis::kGreen;
  m.value = magnitude(k, c.group_threshold);
  const double lo = k.level_of(c.group_threshold_ci[0]), hi = k.level_of(c.group_threshold_ci[1]);
  m.low = std::min(lo, hi);  // NaN ends: no interval drawn
  m.high = std::max(lo, hi);
  if (!std::isfinite(lo) || !std::isfinite(hi)) m.low = m.high = NAN;
  m.at = p.markers.front().at - 0.05;
  m.label = format("group threshold %.3g [%.3g, %.3g]", m.value, m.low, m.high);
  p.markers.front().label = "pooled " + p.markers.front().label;
  p.markers.push_back(m);
}

// Both conditions' fitted functions over their data in one panel (a in blue, b in green).
analysis::Panel comparison_panel(const analysis::Data& da, const analysis::Data& db, const analysis::ComparisonResult& r,
                                 const ConditionSummary& ca, const ConditionSummary& cb, const Condition& ka, const Condition& kb,
                                 const ComparisonSummary& s, analysis::Colour colour_a, analysis::Colour colour_b) {
  const auto panel = [](const analysis::Data& d, const analysis::FitResult& fit, const ConditionSummary& c, const Condition& k) {
    const double lo = k.level_of(c.threshold_ci[0]), hi = k.level_of(c.threshold_ci[1]);
    return analysis::psychometric_panel(d, fit, magnitude(k, c.threshold), {std::min(lo, hi), std::max(lo, hi)}, level_axis_label(k));
  };
  const bool gravity = ka.variety == stimulus::ErrorVariety::Gravity && kb.variety == stimulus::ErrorVariety::Gravity;
  analysis::Panel p = panel(da, r.a, ca, ka);
  if (gravity) in_table_terms(ka, p);
  for (auto& series : p.series) { series.label = ka.id + " " + series.label; series.colour = colour_a; }
  for (auto& m : p.markers) { m.label = ka.id + " " + m.label; m.colour = colour_a; }
  analysis::Panel q = panel(db, r.b, cb, kb);
  if (gravity) in_table_terms(kb, q);
  for (auto& series : q.series) { series.label = kb.id + " " + series.label; series.colour = colour_b; }
  for (auto& m : q.markers) { m.label = kb.id + " " + m.label; m.colour = colour_b; }
  p.series.insert(p.series.end(), q.series.begin(), q.series.end());
  p.markers.insert(p.markers.end(), q.markers.begin(), q.markers.end());
  char title[160];
  std::snprintf(title, sizeof title, "%s vs %s: threshold ratio %.2f, p (thresholds) = %.3g", ka.id.c_str(), kb.id.c_str(), s.ratio, s.p_threshold);
  p.title = title;
  return p;
}

// Every staircase of a session as a compact panel (small multiples: one row per session, one
// column per staircase of the config), replayed through its staircase so that the reversals are
// the staircase's own, with the condition's group threshold as a green line.
std::vector<analysis::Panel> track_panels(const StudyConfig& config, const std::string& participant,
                                          const std::vector<logging::TrialRecord>& trials, const std::vector<ConditionSummary>& rows) {
  const std::vector<StaircaseSlot> slots = staircase_slots(config);
  std::vector<std::vector<staircase::Trial>> by_stair(slots.size());
  for (const auto& t : trials)
    if (t.kind == core::TrialKind::Test && t.staircase >= 0 && t.staircase < static_cast<int>(slots.size()) && !t.put_back)
      by_stair[t.staircase].push_back({t.level, t.positive});
  std::vector<analysis::Panel> panels;
  for (std::size_t stair = 0; stair < slots.size(); ++stair) {
    const std::vector<staircase::Trial>& history = by_stair[stair];
    const Condition& k = config.conditions[slots[stair].condition];
    std::vector<double> levels;
    std::vector<bool> positive;
    for (const staircase::Trial& t : history) { levels.push_back(t.level); positive.push_back(t.positive); }
    std::vector<int> reversals;  // none marked for a log that its config does not replay (a forced resume)
    try {
      if (const auto* config = std::get_if<staircase::StaircaseConfig>(&slots[stair].config))  // QUEST+ has no reversals
        reversals = staircase::Staircase::replay(*config, history).reversal_trials();
    } catch (const std::invalid_argument&) {
    }
    analysis::Panel p = analysis::staircase_panel(levels, positive, reversals, level_axis_label(k));
    p.series[1].colour = condition_colour(slots[stair].condition);
    const bool several = std::count_if(slots.begin(), slots.end(), [&](const StaircaseSlot& o) { return o.condition == slots[stair].condition; }) > 1;
    p.title = k.id + (several ? " #" + std::to_string(stair) : std::string()) + "  " + participant;
    const auto row = std::find_if(rows.begin(), rows.end(), [&](const ConditionSummary& c) { return c.id == k.id; });
    if (row != rows.end() && std::isfinite(row->group_threshold)) {
      analysis::Marker m;
      m.kind = analysis::Marker::Kind::Horizontal;
      m.value = magnitude(k, row->group_threshold);
      m.colour = analysis::kGreen;
      m.label = "group threshold";
      p.markers.push_back(m);
    }
    panels.push_back(std::move(p));
  }
  return panels;
}

}  // namespace ballistic::experiment
