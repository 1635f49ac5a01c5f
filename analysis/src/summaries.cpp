#include "ballistic/analysis/summaries.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "ballistic/core/normal.h"

namespace ballistic::analysis {

namespace {

// The bootstrap interval of a summary's fit, or why there is none.
void add_interval(const Data& data, const FitOptions& options, const BootstrapOptions& bootstrap_options, ThresholdSummary& s) {
  try {
    const BootstrapResult b = bootstrap(data, options, s.fit, bootstrap_options);
    s.ci = b.threshold_ci;
    s.samples = b.threshold_samples;
    if (!std::isfinite(s.ci[0]) || !std::isfinite(s.ci[1]))
      s.message = "no interval: " + std::to_string(b.used) + " of " + std::to_string(b.samples) + " refits reached the target";
  } catch (const std::exception& e) {
    s.message = std::string("no interval: ") + e.what();
  }
}

}  // namespace

ThresholdSummary pooled_threshold(const Data& data, FitOptions options, const std::vector<core::Family>& families,
                                  const BootstrapOptions& bootstrap_options) {
  ThresholdSummary s;
  try {
    s.fit = fit_best(data, options, families, &bootstrap_options.target);
    s.threshold = threshold(s.fit, bootstrap_options.target);
  } catch (const std::exception& e) {  // invalid_argument (no model fits) or domain_error (none reaches the target)
    s.message = e.what();
    return s;
  }
  s.ok = true;
  options.family = s.fit.family;
  add_interval(data, options, bootstrap_options, s);
  return s;
}

ThresholdSummary fitted_threshold(const Data& data, const FitOptions& options, const BootstrapOptions& bootstrap_options) {
  ThresholdSummary s;
  try {
    s.fit = fit(data, options);
    s.threshold = threshold(s.fit, bootstrap_options.target);
  } catch (const std::exception& e) {  // too few levels to fit, or a function that never reaches the target
    s.message = e.what();
    return s;
  }
  s.ok = true;
  add_interval(data, options, bootstrap_options, s);
  if (!s.fit.converged) s.message = s.fit.message + (s.message.empty() ? "" : "; " + s.message);
  return s;
}

GroupSummary group_summary(const std::vector<Data>& participants, const FitOptions& options, const std::vector<core::Family>& families,
                           const Target& target) {
  GroupSummary g;
  try {
    g.group = group_threshold(participants, options, families, target);
    g.ok = true;
  } catch (const std::exception& e) {
    g.message = e.what();
  }
  return g;
}

MeanSummary mean_with_t_interval(const std::vector<double>& values) {
  MeanSummary m;
  double sum = 0;
  for (double v : values) {
    if (!std::isfinite(v)) {
      ++m.left_out;
      continue;
    }
    sum += v;
    ++m.n;
  }
  if (m.n < 2) return m;
  m.mean = sum / m.n;
  double ss = 0;
  for (double v : values)
    if (std::isfinite(v)) ss += (v - m.mean) * (v - m.mean);
  m.sem = std::sqrt(ss / (m.n - 1) / m.n);
  const double t975 = core::student_t_quantile(0.975, m.n - 1);
  m.ci = {m.mean - t975 * m.sem, m.mean + t975 * m.sem};
  return m;
}

Line sensitivity_line(std::vector<LevelResponse> tests, core::Task task, int false_alarms, int noise_trials) {
  std::sort(tests.begin(), tests.end(), [](const LevelResponse& a, const LevelResponse& b) {
    return a.level < b.level || (a.level == b.level && a.positive < b.positive);
  });
  std::vector<double> e, dp;
  for (int bin = 0; bin < 3 && tests.size() >= 9; ++bin) {
    const std::size_t a = tests.size() * bin / 3, z = tests.size() * (bin + 1) / 3;
    double sum = 0, hits = 0;
    for (std::size_t i = a; i < z; ++i) {
      sum += tests[i].level;
      hits += tests[i].positive;
    }
    const double n = static_cast<double>(z - a);
    e.push_back(sum / n);
    dp.push_back(task == core::Task::YesNo ? dprime_yes_no(hits, n, false_alarms, std::max(noise_trials, 1))
                                           : dprime_2afc(std::clamp((hits + 0.5) / (n + 1), 0.01, 0.99)));
  }
  if (e.empty()) return {};
  return regression_with_origin(e, dp);
}

namespace {

// One band of rated test trials against the noise trials.
RocBand roc_band(const std::vector<RatedTrial>& band, const RatingData& noise) {
  RatingData d = noise;
  RocBand r;
  double sum = 0;
  for (const RatedTrial& t : band) {
    d.signal[t.rating] += 1;
    d.signal_n += 1;
    d.signal_yes += t.positive;
    sum += t.level;
  }
  r.trials = static_cast<int>(band.size());
  r.level = sum / r.trials;
  const RocFit fit = sensitivity_from_ratings(d);
  r.dprime = fit.d_a;
  r.dprime_se = fit.d_a_se;
  r.from_ratings = fit.from_ratings;
  r.mu = fit.mu;
  r.sigma = fit.sigma;
  r.yes_no_dprime = dprime_yes_no(d.signal_yes, d.signal_n, d.noise_yes, d.noise_n);
  double hits = 0, fas = 0;
  for (int rating = 0; rating < 10; ++rating) {
    hits += d.signal[rating];
    fas += d.noise[rating];
    r.hit[rating] = hits / d.signal_n;
    r.false_alarm[rating] = fas / d.noise_n;
  }
  return r;
}

}  // namespace

std::vector<RocBand> rating_roc_bands(std::vector<RatedTrial> tests, const RatingData& noise) {
  std::vector<RocBand> bands;
  if (tests.size() < 30 || noise.noise_n < 10) return bands;
  std::stable_sort(tests.begin(), tests.end(), [](const RatedTrial& a, const RatedTrial& b) { return a.level < b.level; });
  for (int band = 0; band < 3; ++band) {
    const std::size_t from = tests.size() * band / 3, to = tests.size() * (band + 1) / 3;
    bands.push_back(roc_band({tests.begin() + static_cast<std::ptrdiff_t>(from), tests.begin() + static_cast<std::ptrdiff_t>(to)}, noise));
  }
  return bands;
}

ThresholdComparison compare_thresholds(const Data& a, const Data& b, const ThresholdSummary& ta, const ThresholdSummary& tb,
                                       const std::map<std::string, double>& people_a, const std::map<std::string, double>& people_b,
                                       const FitOptions& options, const ComparisonOptions& lr, std::uint64_t seed) {
  ThresholdComparison c;
  c.ratio = std::abs(tb.threshold) / std::abs(ta.threshold);
  std::vector<double> ratios;
  for (std::size_t i = 0; i < std::min(ta.samples.size(), tb.samples.size()); ++i) ratios.push_back(tb.samples[i] / ta.samples[i]);
  c.ratio_ci = percentile_interval(std::move(ratios));
  try {
    c.lr = compare_conditions(a, b, options, lr);
    c.tested = true;
  } catch (const std::exception& e) {
    c.message = e.what();
  }
  std::vector<double> log_ratios;
  for (const auto& [id, tb_own] : people_b) {
    const auto it = people_a.find(id);
    const bool usable = it != people_a.end() && it->second > 0 && tb_own > 0 && std::isfinite(it->second) && std::isfinite(tb_own);
    if (usable) log_ratios.push_back(std::log(tb_own / it->second));
    else ++c.left_out;
  }
  c.participants = static_cast<int>(log_ratios.size());
  if (c.participants >= 2) c.p_paired = sign_flip_p(log_ratios, seed);
  return c;
}

std::vector<std::string> estimate_flags(double threshold, std::array<double, 2> ci, bool slope_at_bound, std::array<double, 2> tested) {
  std::vector<std::string> out;
  if (!std::isfinite(threshold)) return {"no estimate"};
  const double tolerance = 1e-9 * std::max(1.0, std::abs(threshold));
  if (std::isfinite(ci[0]) && std::isfinite(ci[1]) && (threshold < ci[0] - tolerance || threshold > ci[1] + tolerance))
    out.push_back("outside its interval");
  if (slope_at_bound) out.push_back("slope at its bound");
  if (std::isfinite(tested[0]) && std::isfinite(tested[1]) && (threshold < tested[0] - tolerance || threshold > tested[1] + tolerance)) {
    char range[96];
    std::snprintf(range, sizeof range, "outside the levels tested (%.3g-%.3g)", tested[0], tested[1]);
    out.push_back(range);
  }
  return out;
}

}  // namespace ballistic::analysis
