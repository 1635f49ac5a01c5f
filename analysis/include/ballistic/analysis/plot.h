// Plots as data: panels of lines, points, reference lines and intervals, with their titles and
// axis labels (units included). ballistic/analysis/plot_png.h draws them.
#pragma once

#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "ballistic/analysis/fit.h"
#include "ballistic/analysis/metric.h"

namespace ballistic::analysis {

struct Colour { float r, g, b; };
inline constexpr Colour kBlue{0.12f, 0.35f, 0.75f}, kGreen{0.15f, 0.6f, 0.25f}, kRed{0.8f, 0.2f, 0.15f},
    kGrey{0.45f, 0.45f, 0.45f}, kBlack{0.0f, 0.0f, 0.0f};

struct Series {
  enum class Style { Line, Points } style = Style::Line;
  std::string label;
  std::vector<double> x, y;
  Colour colour = kBlue;
  std::vector<double> area;   // points: relative areas within the series (its largest drawn 14 px across); empty: equal
  std::vector<bool> hollow;   // points: drawn as rings where true
};

struct Marker {
  enum class Kind { Vertical, Horizontal, Interval } kind = Kind::Vertical;
  double value = 0;           // Vertical: x; Horizontal: y; Interval: the point estimate (x)
  double low = 0, high = 0;   // Interval: [low, high] along x, drawn at height `at`
  double at = 0;
  Colour colour = kRed;
  std::string label;
};

struct Panel {
  std::string title, x_label, y_label;
  std::vector<Series> series;
  std::vector<Marker> markers;
  bool y_from_zero = false;
  double y_min = NAN, y_max = NAN;  // a fixed y range when both are finite (small multiples share one)
};

// The data with its levels in at most `bins` equal-width bins over the non-zero levels (level 0,
// the catch trials, stays apart), each at its trials' mean level: a staircase's hundreds of
// levels with a few trials each become points that can be seen. Data with no more non-zero
// levels than bins comes back as it is. Throws std::invalid_argument for bins < 1.
inline constexpr int kPlotBins = 12;
Data binned_levels(const Data& data, int bins);

// Small multiples laid out in `columns` columns (panel i in column i % columns): each column's
// panels get one fixed y range, from 0 to the highest value any of them shows (series and
// horizontal markers), so that they compare at a glance. A column with nothing above 0 keeps
// its own ranges.
void share_y_ranges(std::vector<Panel>& panels, int columns);

// A fitted psychometric function over its data (binned by binned_levels; point area
// proportional to trials) with the threshold and its interval.
Panel psychometric_panel(const Data& data, const FitResult& fit, double threshold, const std::array<double, 2>& ci,
                         const std::string& level_label);

// A staircase track: the level of each trial, positive responses filled, negative hollow,
// reversals marked.
Panel staircase_panel(const std::vector<double>& levels, const std::vector<bool>& positive,
                      const std::vector<int>& reversal_trials, const std::string& level_label);

// Centre-of-mass velocities over the flight, along the jump and up, of a source and (optionally)
// a modified motion, like the paper's Figure 6.
std::vector<Panel> velocity_panels(const MetricResult& source, const MetricResult* modified);

}  // namespace ballistic::analysis
