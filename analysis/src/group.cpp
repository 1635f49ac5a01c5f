#include "ballistic/analysis/group.h"

#include <algorithm>
#include <limits>
#include <optional>
#include <stdexcept>

#include <Eigen/Dense>
#include <ceres/gradient_problem.h>
#include <ceres/gradient_problem_solver.h>
#include <ceres/jet.h>

#include "ballistic/analysis/bootstrap.h"
#include "ballistic/core/normal.h"
#include "likelihood_model.h"

namespace ballistic::analysis {
namespace {

using namespace detail;
using Jet = ceres::Jet<double, 4>;

// Every participant's negative log-likelihood under one shared (alpha, beta, lambda) and their
// own fourth parameter. Parameters: the shared three in the model's unconstrained coordinates,
// then (yes/no) each participant's criterion.
class GroupLikelihood final : public ceres::FirstOrderFunction {
 public:
  explicit GroupLikelihood(std::vector<Model> models) : models_(std::move(models)) {}

  bool Evaluate(const double* x, double* cost, double* gradient) const override {
    *cost = 0;
    if (gradient) std::fill(gradient, gradient + NumParameters(), 0.0);
    for (std::size_t i = 0; i < models_.size(); ++i) {
      const double fourth = own_fourth() ? x[3 + i] : 0.0;
      if (!gradient) {
        const double u[4] = {x[0], x[1], x[2], fourth};
        double c = 0;
        if (!models_[i](u, &c)) return false;
        *cost += c;
        continue;
      }
      const Jet u[4] = {Jet(x[0], 0), Jet(x[1], 1), Jet(x[2], 2), Jet(fourth, 3)};
      Jet c;
      if (!models_[i](u, &c)) return false;
      *cost += c.a;
      for (int k = 0; k < 3; ++k) gradient[k] += c.v[k];
      if (own_fourth()) gradient[3 + i] = c.v[3];
    }
    return true;
  }

  int NumParameters() const override { return 3 + (own_fourth() ? static_cast<int>(models_.size()) : 0); }

 private:
  bool own_fourth() const { return models_.front().fourth_free; }
  std::vector<Model> models_;
};

Data pooled(const std::vector<Data>& participants) {
  std::vector<double> level, k, n;
  for (const Data& d : participants) {
    level.insert(level.end(), d.level.begin(), d.level.end());
    k.insert(k.end(), d.k.begin(), d.k.end());
    n.insert(n.end(), d.n.begin(), d.n.end());
  }
  return Data::grouped(level, k, n);
}

// A participant's criterion from their catch trials (level 0), or `fallback` without any.
double catch_criterion(const Data& d, double fallback) {
  if (d.level.empty() || d.level.front() != 0.0) return fallback;
  return -core::normal_quantile(std::clamp((d.k.front() + 0.5) / (d.n.front() + 1.0), 0.02, 0.98));
}

// The shared function with participant i's criterion (yes/no) as a FitResult.
FitResult participant_fit(const GroupFit& g, std::size_t i) {
  FitResult r = g.shared;
  if (!g.criteria.empty()) {
    r.criterion = g.criteria[i];
    r.params.gamma = core::normal_cdf(-r.criterion);
  }
  return r;
}

// The pooled fit of participants whose criteria differ can lie where no tested level reaches
// d' > 0, a flat region of the group's likelihood: a grid of lines (or power laws) across the
// tested levels, with the criteria of x, replaces the start when one of its cells is better.
void better_start(const ceres::GradientProblem& problem, const LevelRange& range, Family family, std::vector<double>& x) {
  double best = std::numeric_limits<double>::infinity();
  std::vector<double> trial = x, chosen = x;
  if (!problem.Evaluate(x.data(), &best, nullptr)) best = std::numeric_limits<double>::infinity();
  const core::FamilyTraits& traits = core::traits(family);
  std::vector<double> second;
  for (double b : traits.beta_starts()) second.push_back(traits.positive_beta ? std::log(b) : b);
  for (int i = 0; i < 9; ++i) {
    trial[0] = std::log(range.lo) + i / 8.0 * (std::log(4 * range.hi) - std::log(range.lo));  // log alpha
    for (double b : second) {
      trial[1] = b;
      double cost = 0;
      if (problem.Evaluate(trial.data(), &cost, nullptr) && cost < best) { best = cost; chosen = trial; }
    }
  }
  x = chosen;
}

void check(const std::vector<Data>& participants, const FitOptions& o) {
  if (participants.size() < 2) throw std::invalid_argument("fit_group: need at least two participants");
  if (o.task == Task::YesNo && !is_sdt(o.family))
    throw std::invalid_argument("fit_group: a yes/no group needs an sdt family (" + std::string(core::family_name(o.family)) +
                                "'s d' depends on each participant's guess rate)");
}

// The group fit from `start` (the shared function, and the criteria of these participants), or
// from the pooled fit and each participant's catch trials.
GroupFit fit_group_from(const std::vector<Data>& participants, const FitOptions& o, const GroupFit* start) {
  check(participants, o);
  const Data all = pooled(participants);
  const LevelRange range = level_range(all, o);
  std::vector<Model> models;
  for (const Data& d : participants) models.push_back(make_model(d, o, range));
  const Model& m = models.front();
  const FitResult from = start ? start->shared : fit(all, o);
  double shared_u[4] = {0, 0, 0, 0};
  to_unconstrained(m, o, from, shared_u);
  std::vector<double> x(shared_u, shared_u + 3);
  for (std::size_t i = 0; i < participants.size() && m.fourth_free; ++i)
    x.push_back(start ? start->criteria[i] : catch_criterion(participants[i], from.criterion));

  ceres::GradientProblem problem(new GroupLikelihood(models));
  if (!start && is_sdt(o.family)) better_start(problem, range, o.family, x);
  ceres::GradientProblemSolver::Summary summary;
  ceres::Solve(solver_options(), problem, x.data(), &summary);

  GroupFit g;
  double u[4] = {x[0], x[1], x[2], 0.0}, a, b, l, f;
  m.natural(u, a, b, l, f);
  g.shared.family = o.family;
  g.shared.task = o.task;
  g.shared.params = {a, b, l, 0.5};
  g.shared.se = {0, 0, 0, 0};
  if (!m.fourth_free && o.task == Task::YesNo) {  // a guess rate fixed for everyone
    g.shared.criterion = m.fourth_fixed;
    g.shared.params.gamma = o.fixed_gamma;
  }
  if (m.fourth_free) {
    g.criteria.assign(x.begin() + 3, x.end());
    double mean = 0;
    for (double c : g.criteria) mean += c;
    g.shared.criterion = mean / static_cast<double>(g.criteria.size());
    g.shared.params.gamma = core::normal_cdf(-g.shared.criterion);
  }
  const bool finite = std::all_of(x.begin(), x.end(), [](double v) { return std::isfinite(v); });
  g.converged = summary.IsSolutionUsable() && summary.termination_type == ceres::CONVERGENCE && finite;
  if (!g.converged) g.message = "the solver did not converge: " + summary.message;
  g.shared.converged = g.converged;
  for (std::size_t i = 0; i < participants.size(); ++i) {
    FitResult r = participant_fit(g, i);
    add_likelihood(participants[i], r);
    g.loglik += r.loglik;
  }
  g.shared.loglik = g.loglik;
  return g;
}

// The level where the shared function reaches the target, for these natural parameters.
double shared_threshold(FitResult r, const double theta[3], const Target& t) {
  r.params.alpha = theta[0];
  r.params.beta = theta[1];
  r.params.lambda = theta[2];
  return threshold(r, t);
}

// The delta method on the expected information of every trial, in natural parameters (alpha,
// beta, lambda, then each criterion); lambda counts only when free and off its bounds.
double design_standard_error(const std::vector<Data>& participants, const FitOptions& o, const GroupFit& g, const Target& t) {
  const Parameters& p = g.shared.params;
  const bool lambda_free = o.lambda_max > o.lambda_min && p.lambda > o.lambda_min + 1e-4 && p.lambda < o.lambda_max - 1e-4;
  const int n = static_cast<int>(g.criteria.size()), q = 3 + n;
  Eigen::MatrixXd info = Eigen::MatrixXd::Zero(q, q);
  for (std::size_t i = 0; i < participants.size(); ++i) {
    const Data& d = participants[i];
    const double own = g.criteria.empty() ? (g.shared.task == Task::YesNo ? g.shared.criterion : 0.0) : g.criteria[i];
    const Jet alpha(p.alpha, 0), beta(p.beta, 1), lambda(p.lambda, 2), fourth(own, 3);
    const int index[4] = {0, 1, 2, 3 + static_cast<int>(i)};
    for (std::size_t j = 0; j < d.level.size(); ++j) {
      const Jet pr = core::probability(o.family, o.task, alpha, beta, lambda, fourth, d.level[j]);
      const double v = std::clamp(pr.a, kEps, 1 - kEps);
      const double w = d.n[j] / (v * (1 - v));
      const int used = g.criteria.empty() ? 3 : 4;
      for (int a = 0; a < used; ++a)
        for (int b = 0; b < used; ++b) info(index[a], index[b]) += w * pr.v[a] * pr.v[b];
    }
  }
  if (!lambda_free) {  // a fixed or bounded lapse: drop its row and column
    info.row(2).setZero();
    info.col(2).setZero();
    info(2, 2) = 1;
  }
  Eigen::LDLT<Eigen::MatrixXd> ldlt(info);
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive() || !(ldlt.vectorD().array() > 0).all()) return NAN;
  const double theta[3] = {p.alpha, p.beta, p.lambda};
  Eigen::VectorXd grad = Eigen::VectorXd::Zero(q);
  for (int k = 0; k < (lambda_free ? 3 : 2); ++k) {
    const double h = 1e-6 * std::max(std::abs(theta[k]), 1e-3);
    double up[3] = {theta[0], theta[1], theta[2]}, down[3] = {theta[0], theta[1], theta[2]};
    up[k] += h;
    down[k] -= h;
    try {
      grad(k) = (shared_threshold(g.shared, up, t) - shared_threshold(g.shared, down, t)) / (2 * h);
    } catch (const std::domain_error&) {
      return NAN;  // a step leaves the target's reach: no delta method here
    }
  }
  const double var = grad.dot(ldlt.solve(grad));
  return var >= 0 ? std::sqrt(var) : NAN;
}

// The thresholds of the n fits leaving one participant out (empty when one fails).
std::vector<double> leave_one_out_thresholds(const std::vector<Data>& participants, const FitOptions& o, const GroupFit& full,
                                             const Target& t) {
  const std::size_t n = participants.size();
  if (n < 3) return {};  // a fit needs two participants
  std::vector<double> leave_one_out;
  for (std::size_t i = 0; i < n; ++i) {
    std::vector<Data> rest;
    GroupFit start = full;
    start.criteria.clear();
    for (std::size_t j = 0; j < n; ++j) {
      if (j == i) continue;
      rest.push_back(participants[j]);
      if (!full.criteria.empty()) start.criteria.push_back(full.criteria[j]);
    }
    try {
      const GroupFit g = fit_group_from(rest, o, &start);
      if (!g.converged) return {};
      leave_one_out.push_back(threshold(g.shared, t));
    } catch (const std::exception&) {
      return {};
    }
  }
  return leave_one_out;
}

// The jackknife standard error of values computed without one unit each.
double jackknife_se(const std::vector<double>& leave_one_out) {
  const std::size_t n = leave_one_out.size();
  if (n < 3) return NAN;
  double mean = 0, ss = 0;
  for (double v : leave_one_out) mean += v;
  mean /= static_cast<double>(n);
  for (double v : leave_one_out) ss += (v - mean) * (v - mean);
  return std::sqrt(ss * static_cast<double>(n - 1) / static_cast<double>(n));
}

// Phi^-1 of a Jet (d/dp Phi^-1(p) = 1 / phi(Phi^-1(p))).
template <int N>
ceres::Jet<double, N> quantile(const ceres::Jet<double, N>& p) {
  const double q = core::normal_quantile(p.a);
  return ceres::Jet<double, N>(q, p.v / (std::exp(-0.5 * q * q) / std::sqrt(2 * M_PI)));
}

bool scale_family(Family f) { return f == Family::SignalDetection || f == Family::SignalDetectionLinear || f == Family::Weibull; }

// The log of the level where a scale family's function with alpha = 1 reaches the target, so
// that its threshold is alpha times exp of it (as threshold() reads it); NaN where it never does.
template <class T>
T log_unit_threshold(Family family, Task task, const Target& t, const T& beta, const T& lambda) {
  using std::log;
  const bool probability = t.kind == Target::Kind::Probability;
  if (is_sdt(family)) {
    T d(t.value);
    if (probability) {  // 2AFC: group_threshold refuses yes/no probabilities
      const T core = (T(t.value) - T(0.5) * lambda) / (T(1.0) - lambda);
      if (!(core > T(0.0) && core < T(1.0))) return T(NAN);
      d = T(std::sqrt(2.0)) * quantile(core);
    }
    if (family == Family::SignalDetectionLinear) return d - beta > T(0.0) ? log(d - beta) : T(NAN);
    return d > T(0.0) ? log(d) / beta : T(NAN);
  }
  if (task != Task::TwoInterval) return T(NAN);
  const T f = probability ? (T(t.value) - T(0.5)) / (T(0.5) - lambda) : T(2 * core::normal_cdf(t.value / std::sqrt(2.0)) - 1);
  if (!(f > T(0.0) && f < T(1.0))) return T(NAN);
  return log(-log(T(1.0) - f)) / beta;
}

using Jet6 = ceres::Jet<double, 6>;

// Two conditions' group likelihood with one threshold: parameters a's three shared coordinates
// and criteria, then b's slope and lapse coordinates and criteria; b's log alpha follows from
// a's threshold. Derivative slots: a's three, b's two, the participant's criterion.
class EqualThresholdLikelihood final : public ceres::FirstOrderFunction {
 public:
  EqualThresholdLikelihood(std::vector<Model> a, std::vector<Model> b, const Target& t) : a_(std::move(a)), b_(std::move(b)), t_(t) {}

  int NumParameters() const override { return b_offset() + 2 + criteria(b_); }

  bool Evaluate(const double* x, double* cost, double* gradient) const override {
    const int ib = b_offset();
    const Jet6 au[3] = {Jet6(x[0], 0), Jet6(x[1], 1), Jet6(x[2], 2)}, bu1(x[ib], 3), bu2(x[ib + 1], 4);
    const Jet6 log_tau = au[0] + log_unit(a_.front(), au[1], au[2]);
    const Jet6 bu0 = log_tau - log_unit(b_.front(), bu1, bu2);
    *cost = 0;
    if (gradient) std::fill(gradient, gradient + NumParameters(), 0.0);
    const auto add = [&](const Model& m, const Jet6 (&u3)[3], const double* crit, int crit_at, const int (&slot)[5]) {
      const Jet6 u[4] = {u3[0], u3[1], u3[2], m.fourth_free ? Jet6(*crit, 5) : Jet6(0.0)};
      Jet6 c;
      if (!m(u, &c)) return false;
      *cost += c.a;
      if (gradient) {
        for (int k = 0; k < 5; ++k) gradient[slot[k]] += c.v[k];
        if (m.fourth_free) gradient[crit_at] += c.v[5];
      }
      return true;
    };
    const int slots[5] = {0, 1, 2, ib, ib + 1};
    for (std::size_t i = 0; i < a_.size(); ++i)
      if (!add(a_[i], au, x + 3 + i, 3 + static_cast<int>(i), slots)) return false;
    const Jet6 bu[3] = {bu0, bu1, bu2};
    for (std::size_t i = 0; i < b_.size(); ++i)
      if (!add(b_[i], bu, x + ib + 2 + i, ib + 2 + static_cast<int>(i), slots)) return false;
    return std::isfinite(*cost);
  }

 private:
  static int criteria(const std::vector<Model>& m) { return m.front().fourth_free ? static_cast<int>(m.size()) : 0; }
  int b_offset() const { return 3 + criteria(a_); }
  Jet6 log_unit(const Model& m, const Jet6& u1, const Jet6& u2) const {
    const Jet6 u[4] = {Jet6(0.0), u1, u2, Jet6(0.0)};
    Jet6 alpha, beta, lambda, fourth;
    m.natural(u, alpha, beta, lambda, fourth);
    return log_unit_threshold(m.family, m.task, t_, beta, lambda);
  }
  std::vector<Model> a_, b_;
  Target t_;
};

// Each participant's model of one condition in its group fit's family, with the fit's
// coordinates: the three shared, then the criteria.
struct ConditionModels {
  std::vector<Model> models;
  std::vector<double> x;
  double nll = 0;  // at x
};
ConditionModels condition_models(const std::vector<Data>& people, FitOptions o, const GroupThreshold& g) {
  o.family = g.fit.shared.family;
  const LevelRange range = level_range(pooled(people), o);
  ConditionModels out;
  for (const Data& d : people) out.models.push_back(make_model(d, o, range));
  double u[4] = {0, 0, 0, 0};
  to_unconstrained(out.models.front(), o, g.fit.shared, u);
  out.x.assign(u, u + 3);
  if (out.models.front().fourth_free) out.x.insert(out.x.end(), g.fit.criteria.begin(), g.fit.criteria.end());
  for (std::size_t i = 0; i < people.size(); ++i) {
    const double ui[4] = {u[0], u[1], u[2], out.models.front().fourth_free ? g.fit.criteria[i] : 0.0};
    double c = 0;
    if (!out.models[i](ui, &c)) c = NAN;
    out.nll += c;
  }
  return out;
}

}  // namespace

GroupFit fit_group(const std::vector<Data>& participants, const FitOptions& options) {
  return fit_group_from(participants, options, nullptr);
}

GroupThreshold group_threshold(const std::vector<Data>& participants, FitOptions options, const std::vector<core::Family>& families,
                               const Target& target) {
  if (options.task == Task::YesNo && target.kind == Target::Kind::Probability)
    throw std::invalid_argument("group_threshold: a yes/no group's target must be a d' (each participant has their own P)");
  std::optional<GroupThreshold> best;
  std::string why;
  for (core::Family family : families) {
    options.family = family;
    try {
      GroupThreshold g;
      g.fit = fit_group(participants, options);
      if (!g.fit.converged) { why = g.fit.message; continue; }
      g.threshold = threshold(g.fit.shared, target);
      if (!best || g.fit.loglik > best->fit.loglik) best = std::move(g);
    } catch (const std::invalid_argument& e) {
      why = e.what();
    } catch (const std::domain_error& e) {
      why = e.what();
    }
  }
  if (!best) throw std::invalid_argument("group_threshold: no family fits" + (why.empty() ? std::string() : " (" + why + ")"));
  options.family = best->fit.shared.family;
  best->participants = static_cast<int>(participants.size());
  best->design_se = design_standard_error(participants, options, best->fit, target);
  best->leave_one_out = leave_one_out_thresholds(participants, options, best->fit, target);
  best->se = jackknife_se(best->leave_one_out);
  if (!std::isfinite(best->se)) best->leave_one_out.clear();
  const double t975 = core::student_t_quantile(0.975, best->participants - 1);
  if (std::isfinite(best->se)) best->ci = {best->threshold - t975 * best->se, best->threshold + t975 * best->se};
  return *best;
}

}  // namespace ballistic::analysis

namespace ballistic::analysis {

ThresholdRatio jackknife_ratio(double a, double b, const std::vector<double>& a_without, const std::vector<double>& b_without) {
  ThresholdRatio r;
  if (!(a > 0 && b > 0)) return r;
  r.ratio = b / a;
  r.log_ratio = std::log(r.ratio);
  const std::size_t n = a_without.size();
  if (n != b_without.size() || n < 3) return r;
  std::vector<double> logs;
  for (std::size_t i = 0; i < n; ++i) {
    if (!(a_without[i] > 0 && b_without[i] > 0)) return r;
    logs.push_back(std::log(b_without[i] / a_without[i]));
  }
  r.log_se = jackknife_se(logs);
  const double t975 = core::student_t_quantile(0.975, static_cast<int>(n) - 1);
  r.ci = {std::exp(r.log_ratio - t975 * r.log_se), std::exp(r.log_ratio + t975 * r.log_se)};
  return r;
}

EqualThresholdTest equal_threshold_test(const std::vector<Data>& a, const GroupThreshold& ga, const std::vector<Data>& b,
                                        const GroupThreshold& gb, const FitOptions& options, const Target& target) {
  EqualThresholdTest out;
  const Family fa = ga.fit.shared.family, fb = gb.fit.shared.family;
  if (!scale_family(fa) || !scale_family(fb)) {
    out.message = "the test of equal thresholds needs families whose level is a scale (sdt, sdt-linear, weibull)";
    return out;
  }
  if (!(ga.threshold > 0 && gb.threshold > 0)) {
    out.message = "a condition has no group threshold";
    return out;
  }
  try {
    const ConditionModels ma = condition_models(a, options, ga), mb = condition_models(b, options, gb);
    // From the two fits, with the shared threshold at their geometric mean.
    std::vector<double> x = ma.x;
    x[0] += 0.5 * (std::log(gb.threshold) - std::log(ga.threshold));
    x.insert(x.end(), mb.x.begin() + 1, mb.x.end());
    ceres::GradientProblem problem(new EqualThresholdLikelihood(ma.models, mb.models, target));
    ceres::GradientProblemSolver::Summary summary;
    ceres::Solve(solver_options(), problem, x.data(), &summary);
    double null_nll = 0;
    if (!summary.IsSolutionUsable() || !problem.Evaluate(x.data(), &null_nll, nullptr) || !std::isfinite(ma.nll + mb.nll)) {
      out.message = "the fit with one threshold did not converge: " + summary.message;
      return out;
    }
    double u[4] = {x[0], x[1], x[2], 0.0}, alpha, beta, lambda, fourth;
    ma.models.front().natural(u, alpha, beta, lambda, fourth);
    FitResult shared = ga.fit.shared;
    shared.params.alpha = alpha;
    shared.params.beta = beta;
    shared.params.lambda = lambda;
    out.common = threshold(shared, target);
    out.lr = std::max(0.0, 2 * (null_nll - ma.nll - mb.nll));
    out.p = chi_squared_sf(out.lr, 1);
    out.ok = true;
  } catch (const std::exception& e) {
    out.message = std::string("the test of equal thresholds failed: ") + e.what();
  }
  return out;
}

}  // namespace ballistic::analysis
