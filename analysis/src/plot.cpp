#include "ballistic/analysis/plot.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ballistic::analysis {

void share_y_ranges(std::vector<Panel>& panels, int columns) {
  for (int c = 0; c < columns; ++c) {
    double top = 0;
    for (std::size_t i = c; i < panels.size(); i += columns) {
      for (const auto& s : panels[i].series) for (double y : s.y) if (std::isfinite(y)) top = std::max(top, y);
      for (const auto& m : panels[i].markers) if (m.kind == Marker::Kind::Horizontal) top = std::max(top, m.value);
    }
    for (std::size_t i = c; i < panels.size() && top > 0; i += columns) {
      panels[i].y_min = 0;
      panels[i].y_max = top;
    }
  }
}

Data binned_levels(const Data& d, int bins) {
  if (bins < 1) throw std::invalid_argument("binned_levels: bins must be at least 1");
  std::vector<double> nonzero;
  for (double x : d.level) if (x != 0.0) nonzero.push_back(x);
  if (static_cast<int>(nonzero.size()) <= bins) return d;
  const double lo = *std::min_element(nonzero.begin(), nonzero.end()), hi = *std::max_element(nonzero.begin(), nonzero.end());
  std::vector<double> sum_x(bins + 1, 0.0), k(bins + 1, 0.0), n(bins + 1, 0.0);  // the last: level 0
  for (std::size_t i = 0; i < d.level.size(); ++i) {
    const int b = d.level[i] == 0.0 ? bins : std::min(bins - 1, static_cast<int>((d.level[i] - lo) / (hi - lo) * bins));
    sum_x[b] += d.level[i] * d.n[i];
    k[b] += d.k[i];
    n[b] += d.n[i];
  }
  std::vector<double> level, kk, nn;
  for (int b = 0; b <= bins; ++b)
    if (n[b] > 0) { level.push_back(sum_x[b] / n[b]); kk.push_back(k[b]); nn.push_back(n[b]); }
  return Data::grouped(level, kk, nn);
}

Panel psychometric_panel(const Data& raw, const FitResult& f, double threshold, const std::array<double, 2>& ci,
                         const std::string& level_label) {
  const Data d = binned_levels(raw, kPlotBins);
  Panel p;
  p.title = std::string("Psychometric function (") + std::string(family_name(f.family)) + ", " + std::string(task_name(f.task)) + ")";
  p.x_label = level_label;
  p.y_label = f.task == core::Task::TwoInterval ? "proportion correct" : "proportion 'error'";
  p.y_from_zero = true;
  Series data;
  data.style = Series::Style::Points;
  data.label = d.level.size() < raw.level.size() ? "data, binned (area: trials)" : "data (area: trials)";
  data.colour = kGrey;
  Series catches;  // yes/no: the catch trials at level 0, apart (they outnumber any bin)
  catches.style = Series::Style::Points;
  catches.colour = kBlack;
  for (std::size_t i = 0; i < d.level.size(); ++i) {
    if (d.level[i] == 0.0 && f.task == core::Task::YesNo) {
      catches.x = {0.0};
      catches.y = {d.k[i] / d.n[i]};
      catches.hollow = {true};
      catches.label = "catch trials (" + std::to_string(static_cast<long>(d.n[i])) + ")";
      continue;
    }
    data.x.push_back(d.level[i]);
    data.y.push_back(d.k[i] / d.n[i]);
    data.area.push_back(d.n[i]);
  }
  Series curve;
  curve.label = "fit";
  const double lo = d.level.front(), hi = d.level.back();
  for (int i = 0; i <= 200; ++i) {
    const double x = lo + (hi - lo) * i / 200.0;
    curve.x.push_back(x);
    curve.y.push_back(f.probability(x));
  }
  p.series = {data, curve};
  if (!catches.x.empty()) p.series.push_back(catches);
  Marker m;
  m.kind = Marker::Kind::Interval;
  m.value = threshold;
  m.low = ci[0];
  m.high = ci[1];
  m.at = f.probability(threshold);
  char text[96];
  std::snprintf(text, sizeof text, "threshold %.3g [%.3g, %.3g]", threshold, ci[0], ci[1]);
  m.label = text;
  p.markers = {m};
  return p;
}

Panel staircase_panel(const std::vector<double>& levels, const std::vector<bool>& positive,
                      const std::vector<int>& reversal_trials, const std::string& level_label) {
  Panel p;
  p.title = "Staircase track";
  p.x_label = "trial";
  p.y_label = level_label;
  Series line;
  line.colour = kGrey;
  Series pts;
  pts.style = Series::Style::Points;
  pts.label = "filled: positive, ring: negative";
  for (std::size_t i = 0; i < levels.size(); ++i) {
    line.x.push_back(static_cast<double>(i + 1));
    line.y.push_back(levels[i]);
    pts.x.push_back(static_cast<double>(i + 1));
    pts.y.push_back(levels[i]);
    pts.hollow.push_back(i < positive.size() && !positive[i]);
  }
  Series rev;
  rev.style = Series::Style::Points;
  rev.colour = kRed;
  rev.label = "reversals";
  for (int t : reversal_trials)
    if (t >= 0 && t < static_cast<int>(levels.size())) {
      rev.x.push_back(t + 1);
      rev.y.push_back(levels[t]);
      rev.hollow.push_back(true);
      rev.area.push_back(4.0);
    }
  for (std::size_t i = 0; i < pts.x.size(); ++i) pts.area.push_back(1.0);
  p.series = {line, pts, rev};
  return p;
}

std::vector<Panel> velocity_panels(const MetricResult& src, const MetricResult* mod) {
  std::vector<Panel> out;
  for (int component = 0; component < 2; ++component) {
    Panel p;
    p.title = component == 0 ? "Horizontal velocity of the centre of mass" : "Vertical velocity of the centre of mass";
    p.x_label = "time since the flight's first frame (s)";
    p.y_label = component == 0 ? "velocity along the jump (m/s)" : "vertical velocity (m/s)";
    Series s;
    s.label = "source";
    s.colour = kBlue;
    s.x = src.time;
    s.y = component == 0 ? src.horizontal_velocity : src.vertical_velocity;
    p.series.push_back(s);
    if (mod) {
      Series m;
      m.label = "with error";
      m.colour = kGreen;
      m.x = mod->time;
      m.y = component == 0 ? mod->horizontal_velocity : mod->vertical_velocity;
      p.series.push_back(m);
    }
    out.push_back(p);
  }
  return out;
}

}  // namespace ballistic::analysis
