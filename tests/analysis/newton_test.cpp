// The cold fit's exact derivatives against differences of its own cost, and the Newton fit
// against the line-search fit it replaced, on the same data sets of every family and task.
#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "ballistic/analysis/fit.h"
#include "ballistic/core/random.h"
#include "likelihood_model.h"
#include "newton.h"
#include "reference_fits.h"
#include "refitter.h"

using namespace ballistic::analysis;
using namespace ballistic::core;

namespace {

struct Case {
  Family family;
  Task task;
  bool lapse_free;
  bool fourth_free;
};

std::string name_of(const Case& c) {
  return std::string(family_name(c.family)) + " " + std::string(task_name(c.task)) + (c.lapse_free ? " lapse free" : " no lapse") +
         (c.task == Task::YesNo ? (c.fourth_free ? ", guess free" : ", guess fixed") : "");
}

std::vector<Case> every_case() {
  std::vector<Case> cases;
  for (Family f : all_families())
    for (Task t : {Task::TwoInterval, Task::YesNo})
      for (bool lapse : {true, false})
        for (bool fourth : {true, false})
          if (t == Task::YesNo || fourth) cases.push_back({f, t, lapse, fourth});
  return cases;
}

FitOptions options_of(const Case& c) {
  FitOptions o;
  o.family = c.family;
  o.task = c.task;
  if (!c.lapse_free) o.lambda_max = 0;
  if (c.task == Task::YesNo && !c.fourth_free) o.fixed_gamma = 0.1;
  return o;
}

// How widely the truths vary. Wide: the 50 % point anywhere from below to above the levels, the
// function anywhere from a near step to nearly flat, lapses up to 6 %. Typical: as a study's
// design aims for, the point among the middle levels, moderate slopes, lapses up to 3 %.
enum class Spread { Wide, Typical };

// Levels from 0 (a catch level, in yes/no) to 0.6, the truth drawn as `spread` says; 30 trials a
// level.
Data random_case_data(const Case& c, Spread spread, std::mt19937_64& rng) {
  const std::vector<double> levels = c.task == Task::YesNo ? std::vector<double>{0.0, 0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.6}
                                                           : std::vector<double>{0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.6};
  const auto between = [&](double lo, double hi) { return lo + (hi - lo) * uniform_unit(rng); };
  const bool wide = spread == Spread::Wide;
  const double alpha = wide ? between(0.02, 0.62) : between(0.1, 0.35);
  const double lapse = c.lapse_free ? between(0, wide ? 0.06 : 0.03) : 0.0;
  double beta = 0;
  if (traits(c.family).exponent) beta = wide ? std::exp(between(std::log(0.5), std::log(6.0))) : between(1.5, 4);
  else if (traits(c.family).width) beta = wide ? between(0.005, 0.305) : between(0.04, 0.15);
  else beta = wide ? between(-0.5, 0.5) : between(-0.6, -0.1);  // sdt-linear's intercept
  double fourth = 0.5;
  if (c.task == Task::YesNo) fourth = is_sdt(c.family) ? (wide ? between(-0.2, 1.3) : between(0.7, 1.5))  // a criterion
                                                       : (wide ? between(0.02, 0.32) : between(0.05, 0.2));
  std::vector<double> k, n;
  for (double x : levels) {
    const double p = probability(c.family, c.task, alpha, beta, lapse, fourth, x);
    int hits = 0;
    for (int i = 0; i < 30; ++i) hits += uniform_unit(rng) < p;
    k.push_back(hits);
    n.push_back(30);
  }
  return Data::grouped(levels, k, n);
}

}  // namespace

// The gradient and Hessian of the cost in search coordinates against central differences of the
// cost itself, at points around random data sets' grid starts, for every family, task and
// choice of free parameters.
TEST(Newton, ExactDerivativesMatchDifferencesOfTheCost) {
  using namespace ballistic::analysis::detail;
  std::mt19937_64 rng(7);
  int checked = 0;
  for (const Case& c : every_case()) {
    const FitOptions o = options_of(c);
    for (int trial = 0; trial < 20; ++trial) {
      const Data d = random_case_data(c, Spread::Wide, rng);
      const LevelRange range = level_range(d, o);
      const Model m = make_model(d, o, range);
      double u[4] = {0, 0, 0, 0};
      grid_start(d, o, m, range, u);
      Eigen::Vector4d w = to_search(m, u);
      for (int i = 0; i < 4; ++i) w[i] += 0.2 * (uniform_unit(rng) - 0.5);
      Eigen::Vector4d g;
      Eigen::Matrix4d h;
      const double f = cost_with_derivatives(m, w, g, h);
      if (!std::isfinite(f)) continue;
      EXPECT_NEAR(f, cost_at(m, w), 1e-12 * std::abs(f));
      // Central differences, Richardson-extrapolated from steps h and h / 2 (error of order h^4).
      const double h0 = 1e-4;
      const auto along = [&](int i, double step) {
        Eigen::Vector4d up = w, down = w;
        up[i] += step;
        down[i] -= step;
        return std::pair{up, down};
      };
      for (int i = 0; i < 4; ++i) {
        const bool free = i < 2 || (i == 2 ? m.lambda_free : m.fourth_free);
        const auto slope = [&](double step) {
          const auto [up, down] = along(i, step);
          return (cost_at(m, up) - cost_at(m, down)) / (2 * step);
        };
        const auto curvature = [&](double step) {
          const auto [up, down] = along(i, step);
          Eigen::Vector4d g_up, g_down;
          Eigen::Matrix4d unused;
          cost_with_derivatives(m, up, g_up, unused);
          cost_with_derivatives(m, down, g_down, unused);
          return Eigen::Vector4d((g_up - g_down) / (2 * step));
        };
        const double numeric = free ? (4 * slope(h0 / 2) - slope(h0)) / 3 : 0.0;
        EXPECT_NEAR(g[i], numeric, 1e-6 * std::max(1.0, std::abs(numeric))) << name_of(c) << " gradient " << i;
        const Eigen::Vector4d column = (4 * curvature(h0 / 2) - curvature(h0)) / 3;
        for (int j = 0; j < 4; ++j) {
          const double numeric_h = free ? column[j] : (i == j ? 1.0 : 0.0);
          EXPECT_NEAR(h(j, i), numeric_h, 1e-6 * std::max(1.0, std::abs(numeric_h))) << name_of(c) << " hessian " << i << j;
        }
      }
      ++checked;
    }
  }
  EXPECT_GT(checked, 400);
}

namespace {

// Newton's fit against the line search it replaced (Ceres' L-BFGS from the best cell of a grid of
// starts), on the same 500 random data sets of each of the 36 cases: how many it fits lower,
// equally (deviances within 1e-9 relative, or 1e-9 absolute near 0) and higher, and on how many
// it does not converge where the line search did.
struct Paired {
  int lower = 0, equal = 0, higher = 0, unconverged = 0;
};

Paired compare_fits(const Case& c, Spread spread, std::mt19937_64& rng) {
  const FitOptions o = options_of(c);
  Paired p;
  double worst = 0;
  for (int set = 0; set < 500; ++set) {
    const Data d = random_case_data(c, spread, rng);
    const FitResult now = fit(d, o), before = detail::line_search_fit(d, o);
    const double tolerance = 1e-9 * std::max(1.0, before.deviance);
    if (!now.converged && before.converged && ++p.unconverged <= 2)
      std::printf("  %s set %d did not converge: %s (deviance %.9g against %.9g)\n", name_of(c).c_str(), set, now.message.c_str(), now.deviance,
                  before.deviance);
    if (now.deviance < before.deviance - tolerance) ++p.lower;
    else if (now.deviance <= before.deviance + tolerance) ++p.equal;
    else {
      worst = std::max(worst, now.deviance - before.deviance);
      if (++p.higher <= 2)
        std::printf("  %s set %d: deviance %.9g against %.9g (alpha %g beta %g lambda %g gamma %g; line search %g %g %g %g)\n",
                    name_of(c).c_str(), set, now.deviance, before.deviance, now.params.alpha, now.params.beta, now.params.lambda,
                    now.params.gamma, before.params.alpha, before.params.beta, before.params.lambda, before.params.gamma);
    }
  }
  std::printf("%-42s lower %3d, equal %3d, higher %d (worst by %.3g), unconverged %d\n", name_of(c).c_str(), p.lower, p.equal, p.higher,
              worst, p.unconverged);
  return p;
}

}  // namespace

// Data sets as studies aim to collect: Newton's deviance is equal or lower on every one of the
// 18000, and it converges wherever the line search did.
TEST(Newton, FitsAsWellAsTheLineSearchOnEveryTypicalDataSet) {
  std::mt19937_64 rng(11);
  Paired all;
  for (const Case& c : every_case()) {
    const Paired p = compare_fits(c, Spread::Typical, rng);
    EXPECT_EQ(p.higher, 0) << name_of(c);
    EXPECT_EQ(p.unconverged, 0) << name_of(c);
    all.lower += p.lower, all.equal += p.equal, all.higher += p.higher, all.unconverged += p.unconverged;
  }
  std::printf("all: lower %d, equal %d, higher %d, unconverged %d\n", all.lower, all.equal, all.higher, all.unconverged);
}

// Data sets of every kind, steep functions beyond the levels and flat ones among them: their
// likelihoods often have several minima (a step in each gap between levels; a lapse at 0 or
// inside its range), and a search from one start, the line search's or Newton's, may end in any.
// Newton's searches from more starts where a fit looks doubtful: it ends lower on more than 50
// data sets for each one where it ends higher, and converges wherever the line search did.
TEST(Newton, FitsLowerThanTheLineSearchOnDataSetsOfEveryKind) {
  std::mt19937_64 rng(12);
  Paired all;
  for (const Case& c : every_case()) {
    const Paired p = compare_fits(c, Spread::Wide, rng);
    all.lower += p.lower, all.equal += p.equal, all.higher += p.higher, all.unconverged += p.unconverged;
  }
  std::printf("all: lower %d, equal %d, higher %d, unconverged %d\n", all.lower, all.equal, all.higher, all.unconverged);
  EXPECT_GT(all.lower, 50 * all.higher);
  EXPECT_EQ(all.unconverged, 0);
}

// The bootstrap's refits (Newton's method from the fit) against the line-search refits they
// replaced (Ceres' L-BFGS from the fit), on the same parametric bootstrap samples: 200 samples of
// each of 20 typical data sets in four cases. Both are searches from the fit, and a sample's
// likelihood may have another minimum nearby (measured: lower on 7900 of 16000, higher on 220):
// Newton's ends lower more than 20 times as often as higher, and converges wherever the line
// search did.
TEST(Newton, RefitsAsWellAsTheLineSearchOnBootstrapSamples) {
  std::mt19937_64 rng(13);
  Paired all;
  for (const Case& c : {Case{Family::CumulativeNormal, Task::TwoInterval, true, true}, Case{Family::CumulativeNormal, Task::YesNo, true, true},
                        Case{Family::Weibull, Task::TwoInterval, true, true}, Case{Family::SignalDetection, Task::YesNo, false, true}}) {
    const FitOptions o = options_of(c);
    Paired p;
    for (int set = 0; set < 20; ++set) {
      const Data d = random_case_data(c, Spread::Typical, rng);
      const FitResult fitted = fit(d, o);
      const detail::Refitter refitter(d, o, fitted);
      for (int sample = 0; sample < 200; ++sample) {
        Data s = d;
        for (std::size_t i = 0; i < d.level.size(); ++i) {
          const double prob = fitted.probability(d.level[i]);
          s.k[i] = 0;
          for (int t = 0; t < static_cast<int>(d.n[i]); ++t) s.k[i] += uniform_unit(rng) < prob;
        }
        const FitResult now = refitter.refit(s), before = detail::line_search_refit(s, o, fitted);
        const double tolerance = 1e-9 * std::max(1.0, before.deviance);
        p.unconverged += !now.converged && before.converged;
        if (now.deviance < before.deviance - tolerance) ++p.lower;
        else if (now.deviance <= before.deviance + tolerance) ++p.equal;
        else ++p.higher;
      }
    }
    std::printf("%-42s lower %4d, equal %4d, higher %d, unconverged %d\n", name_of(c).c_str(), p.lower, p.equal, p.higher, p.unconverged);
    all.lower += p.lower, all.equal += p.equal, all.higher += p.higher, all.unconverged += p.unconverged;
  }
  std::printf("all: lower %d, equal %d, higher %d, unconverged %d\n", all.lower, all.equal, all.higher, all.unconverged);
  EXPECT_GT(all.lower, 20 * all.higher);
  EXPECT_EQ(all.unconverged, 0);
}
