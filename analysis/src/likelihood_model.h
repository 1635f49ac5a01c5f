// The likelihood of psychometric data in unconstrained coordinates, shared by the fits of one
// data set (fit.cpp) and of a group (group.cpp). Internal to the analysis library.
#pragma once

#include <cmath>

#include <ceres/gradient_problem_solver.h>

#include "ballistic/analysis/fit.h"
#include "ballistic/core/psychometric.h"

namespace ballistic::analysis::detail {

using core::Family;
using core::is_sdt;
using core::Task;

constexpr double kEps = 1e-12;

// The model in unconstrained coordinates u: alpha (or log alpha), log beta (sdt-linear: the
// intercept beta), logit lambda, and
// logit gamma (yes/no) or the criterion c (sdt yes/no).
struct Model {
  const Data* data;
  Family family;
  Task task;
  double lmin, lmax;
  bool lambda_free;
  bool fourth_free;   // gamma or c
  double fourth_fixed;
  double gmax;
  double u_lo[4], u_hi[4];  // box that keeps every evaluation finite

  bool alpha_log = false, beta_log = false;  // the family's positive_levels and positive_beta (make_model)

  bool log_alpha() const { return alpha_log; }
  bool log_beta() const { return beta_log; }  // else beta is an intercept
  bool sdt_yes_no() const { return is_sdt(family) && task == Task::YesNo; }

  template <class T>
  void natural(const T* raw, T& alpha, T& beta, T& lambda, T& fourth) const {
    using std::exp;
    T u[4];
    for (int i = 0; i < 4; ++i) u[i] = raw[i] < T(u_lo[i]) ? T(u_lo[i]) : raw[i] > T(u_hi[i]) ? T(u_hi[i]) : raw[i];
    alpha = log_alpha() ? exp(u[0]) : u[0];
    beta = log_beta() ? exp(u[1]) : u[1];
    lambda = lambda_free ? T(lmin) + T(lmax - lmin) / (T(1.0) + exp(-u[2])) : T(lmin);
    if (!fourth_free) fourth = T(fourth_fixed);
    else if (sdt_yes_no()) fourth = u[3];
    else fourth = T(gmax) / (T(1.0) + exp(-u[3]));
  }

  template <class T>
  T nll_natural(const T& alpha, const T& beta, const T& lambda, const T& fourth) const {
    using std::log;
    T sum(0.0);
    for (std::size_t i = 0; i < data->level.size(); ++i) {
      const double k = data->k[i], n = data->n[i];
      auto [p, q] = core::probability_and_complement(family, task, alpha, beta, lambda, fourth, data->level[i]);
      if (k > 0) sum -= T(k) * log(p < T(kEps) ? T(kEps) : p);
      if (n - k > 0) sum -= T(n - k) * log(q < T(kEps) ? T(kEps) : q);
    }
    return sum;
  }

  template <class T>
  bool operator()(const T* u, T* cost) const {
    // Outside the box the model is not evaluated: the line search steps back instead of
    // sliding along a flat, clamped region.
    for (int i = 0; i < 4; ++i)
      if (u[i] < T(u_lo[i]) || u[i] > T(u_hi[i])) return false;
    T a, b, l, f;
    natural(u, a, b, l, f);
    *cost = nll_natural(a, b, l, f);
    return finite(*cost);  // an invalid point makes the line search step back
  }

  // The value and, for Ceres' Jets, every derivative: Ceres 2.1's isfinite(Jet) looks at the
  // value only, and a NaN derivative at a finite value (a logistic's tail underflowing) made its
  // line search abort the process ("f_low input to Wolfe Zoom invalid").
  static bool finite(double x) { return std::isfinite(x); }
  template <class J>
  static bool finite(const J& x) {
    return std::isfinite(x.a) && x.v.allFinite();
  }
};

inline double logit(double p) { return std::log(p / (1 - p)); }

// Where a fit looks: the lowest and highest informative levels (positive ones for the
// families that need them). Throws std::invalid_argument for data that cannot be fitted.
struct LevelRange {
  double lo, hi;
  bool positive_only;
};
LevelRange level_range(const Data& data, const FitOptions& o);

// The model for these data and options, with the box of unconstrained coordinates that keeps
// every evaluation finite over `range`.
Model make_model(const Data& data, const FitOptions& o, const LevelRange& range);

// An earlier fit's parameters in the model's unconstrained coordinates (u[2] and u[3] are left
// alone when lambda or the fourth parameter is fixed).
void to_unconstrained(const Model& m, const FitOptions& o, const FitResult& fit, double u[4]);

// The start a fit of `data` searches from: the best cell of a coarse grid of threshold and
// slope over `range` (lapse mid-range, fourth from the lowest level's rate), in u. Allocates
// nothing.
void grid_start(const Data& data, const FitOptions& o, const Model& m, const LevelRange& range, double u[4]);

// r's parameters from the model's natural ones (alpha, beta, lambda, fourth): the fourth is the
// guess rate in yes/no, the criterion c in signal-detection yes/no (gamma = Phi(-c)); 2AFC's
// guess rate is 0.5.
void set_parameters(const Model& m, const double natural[4], FitResult& r);

// The binomial log-likelihood (coefficients included) and the deviance against the saturated
// model of `data` under r's parameters, into r.loglik and r.deviance.
void add_likelihood(const Data& data, FitResult& r);

// Whether the fitted function does most of its rising (from a tenth to nine tenths of the way
// from its floor to its ceiling) within two gaps between the data's levels (`beyond_ends`: or
// between an end level and a gap beyond it): then its likelihood has a minimum for each gap its
// step may sit in.
bool rises_within_two_gaps(const Data& data, const FitResult& fitted, bool beyond_ends = false);

// The gradient solver's settings of every fit.
ceres::GradientProblemSolver::Options solver_options();

}  // namespace ballistic::analysis::detail
