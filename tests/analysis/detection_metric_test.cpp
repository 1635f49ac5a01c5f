#include <cmath>
#include <fstream>
#include <map>
#include <random>
#include <vector>
#include <algorithm>

#include <gtest/gtest.h>

#include "ballistic/analysis/detection.h"
#include "ballistic/analysis/metric.h"
#include "ballistic/analysis/plot.h"
#include "ballistic/stimulus/bvh.h"
#include "ballistic/stimulus/perturb.h"
#include "ballistic/stimulus/synthetic.h"
#include "ballistic/core/normal.h"
#include "ballistic/core/random.h"
#include "support.h"

using namespace ballistic::stimulus;
using namespace ballistic::analysis;
using namespace ballistic::core;
using namespace ballistic::testing;

TEST(Dprime, PapersExamples) {
  BALLISTIC_REQUIRE_SHARED();
  const auto rows = read_tsv(shared_dir() / "reference" / "dprime_examples.tsv");
  ASSERT_FALSE(rows.empty());
  for (const auto& row : rows)
    EXPECT_NEAR(dprime_yes_no(std::stod(row.at("hit_rate")), std::stod(row.at("false_alarm_rate"))),
                std::stod(row.at("dprime")), 0.01) << row.at("hit_rate") << " " << row.at("false_alarm_rate");
}

TEST(Dprime, CorrectionsAndTwoInterval) {
  // 20 of 20 hits: log-linear uses 20.5 / 21, half-count 1 - 1/40.
  const double f = 0.25;
  EXPECT_NEAR(dprime_yes_no(20, 20, 5, 20, RateCorrection::LogLinear),
              ballistic::core::normal_quantile(20.5 / 21) - ballistic::core::normal_quantile(5.5 / 21), 1e-12);
  EXPECT_NEAR(dprime_yes_no(20, 20, 5, 20, RateCorrection::HalfCount),
              ballistic::core::normal_quantile(1 - 1.0 / 40) - ballistic::core::normal_quantile(f), 1e-12);
  EXPECT_THROW(dprime_yes_no(20, 20, 5, 20, RateCorrection::None), std::domain_error);
  EXPECT_THROW(dprime_yes_no(21, 20, 5, 20), std::invalid_argument);
  EXPECT_NEAR(dprime_2afc(ballistic::core::normal_cdf(1.0 / std::sqrt(2.0))), 1.0, 1e-12);
  EXPECT_NEAR(dprime_2afc(0.5), 0.0, 1e-12);
}

TEST(Ratings, BinormalFitRecoversThePlantedModel) {
  // Expected rating counts from signal N(1.5, 1.2) and noise N(0, 1) with fixed criteria.
  const double mu = 1.5, sigma = 1.2;
  const double t[9] = {2.5, 2.0, 1.5, 1.0, 0.5, 0.0, -0.5, -1.0, -1.5};
  RatingData d;
  for (int k = 0; k < 10; ++k) {
    const double hi = k == 0 ? 1.0 : ballistic::core::normal_cdf(t[k - 1]), lo = k == 9 ? 0.0 : ballistic::core::normal_cdf(t[k]);
    const double his = k == 0 ? 1.0 : ballistic::core::normal_cdf((t[k - 1] - mu) / sigma),
                 los = k == 9 ? 0.0 : ballistic::core::normal_cdf((t[k] - mu) / sigma);
    d.noise[k] = 1000 * (hi - lo);
    d.signal[k] = 1000 * (his - los);
  }
  d.signal_yes = 700; d.signal_n = 1000; d.noise_yes = 300; d.noise_n = 1000;
  const RocFit r = sensitivity_from_ratings(d);
  EXPECT_TRUE(r.from_ratings);
  EXPECT_NEAR(r.mu, mu, 1e-3);
  EXPECT_NEAR(r.sigma, sigma, 1e-3);
  EXPECT_NEAR(r.d_a, mu * std::sqrt(2 / (1 + sigma * sigma)), 1e-3);
}

TEST(Ratings, OnlyZerosAndNinesFallBackToTheClassification) {
  RatingData d;
  d.signal[0] = 30; d.signal[9] = 10;
  d.noise[0] = 8; d.noise[9] = 32;
  d.signal_yes = 30; d.signal_n = 40; d.noise_yes = 8; d.noise_n = 40;
  const RocFit r = sensitivity_from_ratings(d);
  EXPECT_FALSE(r.from_ratings);
  EXPECT_NEAR(r.d_a, dprime_yes_no(30, 40, 8, 40), 1e-12);
  // Its standard error: Macmillan & Creelman's variance at the log-linear rates 30.5/41 and 8.5/41.
  const auto part = [](double p, double n) {
    const double z = ballistic::core::normal_quantile(p), phi = std::exp(-0.5 * z * z) / std::sqrt(2 * M_PI);
    return p * (1 - p) / (n * phi * phi);
  };
  EXPECT_NEAR(r.d_a_se, std::sqrt(part(30.5 / 41, 40) + part(8.5 / 41, 40)), 1e-12);
}

TEST(Regression, LineThroughThePointsPlusTheOrigin) {
  // Normal equations: residuals sum to zero and are orthogonal to E, the origin included.
  const std::vector<double> e = {0.05, 0.1, 0.2}, d = {0.3, 0.5, 1.1};
  const Line l = regression_with_origin(e, d);
  double r0 = 0 - l.intercept, s = r0, se = 0;
  for (std::size_t i = 0; i < e.size(); ++i) {
    const double r = d[i] - (l.intercept + l.slope * e[i]);
    s += r;
    se += r * e[i];
  }
  EXPECT_NEAR(s, 0.0, 1e-12);
  EXPECT_NEAR(se, 0.0, 1e-12);
  EXPECT_NEAR(magnitude_at({0.05, 2.0}, 0.25), 0.1, 1e-12);
  EXPECT_THROW(magnitude_at({0.0, 0.0}, 0.25), std::domain_error);
}

TEST(Regression, Table2FollowsFromTable1) {
  BALLISTIC_REQUIRE_SHARED();
  std::map<std::string, Line> lines;
  for (const auto& row : read_tsv(shared_dir() / "reference" / "table1_sensitivity.tsv"))
    lines[row.at("condition")] = {std::stod(row.at("intercept")), std::stod(row.at("slope"))};
  for (const auto& row : read_tsv(shared_dir() / "reference" / "table2_thresholds.tsv")) {
    const std::string v = row.at("variety");
    const double d = std::stod(row.at("target_dprime"));
    const double lower = std::stod(row.at("lower")), upper = std::stod(row.at("upper"));
    if (v == "gravity") {
      EXPECT_NEAR(-9.8 + magnitude_at(lines["G_decr"], d), upper, 0.15);
      EXPECT_NEAR(-9.8 - magnitude_at(lines["G_incr"], d), lower, 0.15);
    } else {
      const std::string p = v == "horizontal" ? "H_" : "V_";
      EXPECT_NEAR(magnitude_at(lines[p + "accel"], d), upper, 0.015) << v;
      EXPECT_NEAR(-magnitude_at(lines[p + "decel"], d), lower, 0.015) << v;
    }
  }
}

TEST(Metric, ConstantsFileMatchesTheBuiltInDefaults) {
  BALLISTIC_REQUIRE_SHARED();
  std::ifstream in(shared_dir() / "reference" / "metric_constants.tsv");
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  const MetricThresholds t = MetricThresholds::parse_tsv(text, "metric_constants.tsv");
  const MetricThresholds p = MetricThresholds::paper();
  EXPECT_EQ(t.window, p.window);
  EXPECT_EQ(t.gravity, p.gravity);
  EXPECT_EQ(t.h_err_lower, p.h_err_lower);
  EXPECT_EQ(t.h_err_upper, p.h_err_upper);
  EXPECT_EQ(t.v_err_lower, p.v_err_lower);
  EXPECT_EQ(t.v_err_upper, p.v_err_upper);
  EXPECT_EQ(t.g_eff_lower, p.g_eff_lower);
  EXPECT_EQ(t.g_eff_upper, p.g_eff_upper);
  EXPECT_EQ(t.flight_clearance, p.flight_clearance);
}

TEST(Metric, BadConstantsNameTheLine) {
  const auto message = [](const char* text) {
    try { MetricThresholds::parse_tsv(text, "t.tsv"); } catch (const std::invalid_argument& e) { return std::string(e.what()); }
    return std::string("no error");
  };
  EXPECT_NE(message("name\tvalue\nwindow\tabc\n").find("t.tsv:2:"), std::string::npos);
  EXPECT_NE(message("name\tvalue\nwarp\t1\n").find("unknown constant 'warp'"), std::string::npos);
  EXPECT_NE(message("name\tvalue\nh_err_upper\t-1\n").find("straddle"), std::string::npos);
  EXPECT_NE(message("window\t0.1\n").find("t.tsv:1:"), std::string::npos);
  EXPECT_EQ(message("name\tvalue\nh_err_upper\t0.2\n"), "no error");
}

TEST(Metric, PassesTheBuiltInJumps) {
  for (int i = 1; i <= 7; ++i) {
    const MetricResult r = evaluate_metric(builtin_jump(i));
    EXPECT_TRUE(r.pass) << "jump " << i << ": g_eff " << r.g_eff << ", h " << r.h_err_min << ".." << r.h_err_max
                        << ", v " << r.v_err_min << ".." << r.v_err_max;
    EXPECT_NEAR(r.g_eff, -9.8, 1e-6);
    EXPECT_NEAR(r.h_err_max, 0.0, 1e-6);
  }
}

TEST(Metric, RecoversInjectedErrors) {
  std::vector<Motion> sources;
  for (int i = 1; i <= 7; ++i) sources.push_back(builtin_jump(i));
  for (const auto& clip : cmu_clips()) sources.push_back(read_bvh(clip));
  for (std::size_t s = 0; s < sources.size(); ++s) {
    SCOPED_TRACE("source " + std::to_string(s));
    const SourceJump src = prepare_source(sources[s]);
    // Eq. 2 reads two single-frame velocities; on a capture clip their noise moves g_eff by up
    // to about 8 % (the clip's own g_eff is off its fitted gravity by as much), so the tight check
    // is made on the built-in jumps and the CMU clips get the looser one. The tight one is 4 %:
    // the flight the metric finds by the 7 cm rule can end one frame into the after-landing seam, which closes the landing frame's rounding (up to half a frame's
    // fall) and so bends that frame's velocity by a few cm/s.
    const double tolerance = s < 7 ? 0.04 : 0.10;
    // The after-landing seam keeps the flight exactly ballistic: the metric reads the pure error
    // (the paper's seam carries the landing velocity's change into the flight's second half).
    for (double g : {-7.0, -9.0, -11.0, -13.0}) {
      ErrorSpec spec = ErrorSpec::gravity_error(g);
      spec.deseam = Deseam::AfterLanding;
      const MetricResult r = evaluate_metric(apply_error(src, spec));
      EXPECT_NEAR(r.g_eff, g, tolerance * std::abs(g)) << "G' " << g;
    }
    if (s >= 7) continue;  // capture noise hides small velocity errors in the CMU clips' own windows
    for (double e : {-0.5, -0.2, -0.1, 0.1, 0.2, 0.5}) {
      const MetricResult r = evaluate_metric(apply_error(src, ErrorSpec::horizontal_error(e)));
      const double extreme = e > 0 ? r.h_err_max : r.h_err_min;
      EXPECT_NEAR(extreme, e, 0.1 * std::abs(e)) << "E " << e;
    }
    // Within Table 2's horizontal limits, [-0.13, 0.10] m/s, a motion passes; beyond, it fails.
    for (double e : {-0.3, -0.2, -0.1, 0.05, 0.15, 0.3}) {
      const MetricResult r = evaluate_metric(apply_error(src, ErrorSpec::horizontal_error(e)));
      EXPECT_EQ(r.pass, e > -0.13 && e < 0.10) << "E " << e;
    }
  }
}

// Issue 11, Done 4: the rating ROC recovers a known d' without bias and reports an honest standard
// error. Data sets of 500 signal and 500 noise trials, equal-variance binormal evidence rated on
// nine criteria spread over both distributions; 400 of them per d' rather than the 50, so
// that the check is of the estimator and not of the seed (over 50 the mean's own standard error is
// a third of the 0.03 allowed, and the spread's a tenth of itself).
TEST(Ratings, FittedDprimeIsUnbiasedAndItsStandardErrorMatchesTheSpread) {
  BALLISTIC_HEAVY_TEST();
  for (const double dprime : {0.5, 1.0, 2.0}) {
    SCOPED_TRACE("d' = " + std::to_string(dprime));
    std::mt19937_64 rng(ballistic::core::derive_seed(11, {static_cast<std::uint64_t>(dprime * 10)}));
    double t[9];
    for (int k = 0; k < 9; ++k) t[k] = dprime + 1.0 - k * (dprime + 2.0) / 8;  // t_0 > ... > t_8
    std::vector<double> fits, errors;
    for (int set = 0; set < 400; ++set) {
      RatingData d;
      for (const bool signal : {true, false})
        for (int trial = 0; trial < 500; ++trial) {
          const double e = (signal ? dprime : 0.0) + ballistic::core::normal_quantile(std::clamp(ballistic::core::uniform_unit(rng), 1e-12, 1 - 1e-12));
          int rating = 9;
          for (int k = 0; k < 9; ++k)
            if (e > t[k]) { rating = k; break; }
          (signal ? d.signal : d.noise)[rating] += 1;
          const bool yes = rating <= 4;
          if (signal) { d.signal_n += 1; d.signal_yes += yes; } else { d.noise_n += 1; d.noise_yes += yes; }
        }
      const RocFit r = sensitivity_from_ratings(d);
      ASSERT_TRUE(r.from_ratings);
      ASSERT_TRUE(std::isfinite(r.d_a_se));
      fits.push_back(r.d_a);
      errors.push_back(r.d_a_se);
    }
    double mean = 0, mean_se = 0, var = 0;
    for (std::size_t i = 0; i < fits.size(); ++i) { mean += fits[i] / fits.size(); mean_se += errors[i] / fits.size(); }
    for (const double f : fits) var += (f - mean) * (f - mean) / (fits.size() - 1);
    EXPECT_NEAR(mean, dprime, 0.03);
    EXPECT_NEAR(mean_se, std::sqrt(var), 0.2 * std::sqrt(var));
  }
}

// Plots bin a staircase's many levels: at most kPlotBins points over the non-zero levels plus
// level 0 on its own, every trial kept, each point at its trials' mean level inside its bin.
TEST(Plot, ManyLevelsAreBinnedKeepingEveryTrial) {
  std::vector<double> level, k, n;
  for (int i = 0; i < 300; ++i) {
    level.push_back(0.01 + 0.003 * i);
    k.push_back(i % 3);
    n.push_back(2 + i % 4);
  }
  level.push_back(0.0);
  k.push_back(30);
  n.push_back(100);
  const ballistic::analysis::Data d = ballistic::analysis::Data::grouped(level, k, n);
  const ballistic::analysis::Data b = ballistic::analysis::binned_levels(d, ballistic::analysis::kPlotBins);
  ASSERT_EQ(b.level.size(), static_cast<std::size_t>(ballistic::analysis::kPlotBins) + 1);
  EXPECT_EQ(b.level.front(), 0.0);
  EXPECT_EQ(b.k.front(), 30.0);
  EXPECT_EQ(b.n.front(), 100.0);
  double kk = 0, nn = 0;
  for (std::size_t i = 0; i < b.level.size(); ++i) { kk += b.k[i]; nn += b.n[i]; }
  double k_all = 0;
  for (double v : d.k) k_all += v;
  EXPECT_DOUBLE_EQ(kk, k_all);
  EXPECT_DOUBLE_EQ(nn, d.total());
  const double width = (0.01 + 0.003 * 299 - 0.01) / ballistic::analysis::kPlotBins;
  for (std::size_t i = 1; i < b.level.size(); ++i) {
    const double lo = 0.01 + width * static_cast<double>(i - 1);
    EXPECT_GE(b.level[i], lo - 1e-12) << i;
    EXPECT_LE(b.level[i], lo + width + 1e-12) << i;
  }
  // A few levels stay as they are.
  const ballistic::analysis::Data few = ballistic::analysis::Data::grouped({0.1, 0.2, 0.3}, {1, 2, 3}, {5, 5, 5});
  EXPECT_EQ(ballistic::analysis::binned_levels(few, 12).level, few.level);
}
