#include "newton.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

namespace ballistic::analysis::detail {
namespace {

constexpr double kInvSqrt2Pi = 0.39894228040143267794;
constexpr double kHuge = std::numeric_limits<double>::infinity();

// The lapse and the fourth parameter with their first two derivatives in w2 and w3 (0 when the
// model holds them fixed): lambda = min + (max - min) sin^2 w2, gamma = max sin^2 w3, c = w3.
struct Nuisance {
  double lambda, lambda1, lambda2;
  double fourth, fourth1, fourth2;
};

Nuisance nuisance_at(const Model& m, const Eigen::Vector4d& w) {
  Nuisance n{m.lmin, 0, 0, m.fourth_fixed, 0, 0};
  if (m.lambda_free) {
    const double s = std::sin(w[2]), c = std::cos(w[2]), span = m.lmax - m.lmin;
    n.lambda = m.lmin + span * s * s;
    n.lambda1 = 2 * span * s * c;
    n.lambda2 = 2 * span * (c * c - s * s);
  }
  if (m.fourth_free && m.sdt_yes_no()) {
    n.fourth = w[3];
    n.fourth1 = 1;
  } else if (m.fourth_free) {
    const double s = std::sin(w[3]), c = std::cos(w[3]);
    n.fourth = m.gmax * s * s;
    n.fourth1 = 2 * m.gmax * s * c;
    n.fourth2 = 2 * m.gmax * (c * c - s * s);
  }
  return n;
}

// A level's location z and its derivatives in (w0, w1); all derivatives 0 where the level's
// probability does not depend on them (a Weibull's level 0, d' clipped at 0).
struct Location {
  double z = 0, z0 = 0, z1 = 0, z00 = 0, z01 = 0, z11 = 0;
  bool constant = false;
};

// scale: e^-w1 (cumnorm, logistic, gumbel), e^w1 (weibull, sdt), e^-w0 (sdt-linear).
Location location_of(Family family, double x, const Eigen::Vector4d& w, double scale) {
  Location l;
  switch (family) {
    case Family::CumulativeNormal:
    case Family::Logistic:
    case Family::Gumbel:  // z = (x - alpha) / beta
      l.z = (x - w[0]) * scale;
      l.z0 = -scale, l.z1 = -l.z, l.z01 = scale, l.z11 = l.z;
      return l;
    case Family::Weibull:
    case Family::SignalDetection:  // z = beta (log |x| - log alpha): the Weibull's log of -log(1 - F), the sdt's log d'
      if (x == 0 || (family == Family::Weibull && x < 0)) {
        l.constant = true;
        return l;
      }
      l.z = (std::log(std::abs(x)) - w[0]) * scale;
      l.z0 = -scale, l.z1 = l.z, l.z01 = -scale, l.z11 = l.z;
      return l;
    case Family::SignalDetectionLinear: {  // z = d' = intercept + |x| / alpha, clipped at 0
      const double ratio = std::abs(x) * scale;
      l.z = w[1] + ratio;
      if (x == 0 || l.z < 0) return Location{0, 0, 0, 0, 0, 0, true};
      l.z0 = -ratio, l.z1 = 1, l.z00 = ratio;
      return l;
    }
  }
  return l;
}

double scale_of(Family family, const Eigen::Vector4d& w) {
  switch (family) {
    case Family::Weibull:
    case Family::SignalDetection: return std::exp(w[1]);
    case Family::SignalDetectionLinear: return std::exp(-w[0]);
    default: return std::exp(-w[1]);
  }
}

// {F, 1 - F, F', F''} of a sigmoid family at z (the Weibull's in its Gumbel form), each without
// cancellation or overflow.
void sigmoid_terms(Family family, double z, double& f, double& fc, double& f1, double& f2) {
  switch (family) {
    case Family::CumulativeNormal: {
      const double tail = 0.5 * std::erfc(std::abs(z) * core::kSqrtHalf);
      f = z < 0 ? tail : 1 - tail;
      fc = z < 0 ? 1 - tail : tail;
      f1 = kInvSqrt2Pi * std::exp(-0.5 * z * z);
      f2 = -z * f1;
      return;
    }
    case Family::Logistic: {
      const double e = std::exp(-std::abs(z)), near = 1 / (1 + e), far = e * near;
      f = z < 0 ? far : near;
      fc = z < 0 ? near : far;
      f1 = near * far;
      f2 = f1 * (fc - f);
      return;
    }
    default: {  // gumbel and weibull: F = 1 - exp(-e^z)
      const double t = std::exp(z);
      fc = std::exp(-t);
      f = -std::expm1(-t);
      f1 = std::exp(z - t);
      f2 = f1 == 0 ? 0 : f1 * (1 - t);
      return;
    }
  }
}

// A level's probability P of a positive answer and Q = 1 - P with P's partial derivatives in
// (z, lambda, fourth); P_lambda,lambda is 0 for every family.
struct Response {
  double p, q;
  double pz = 0, pzz = 0, pl = 0, pf = 0, pzl = 0, pzf = 0, plf = 0, pff = 0;
};

Response response_of(const Model& m, const Location& at, const Nuisance& nu) {
  Response r{};
  const double lambda = nu.lambda;
  if (!is_sdt(m.family)) {
    const bool guess_free = m.task == Task::YesNo;
    const double gamma = guess_free ? nu.fourth : 0.5, span = 1 - gamma - lambda;
    double f = 0, fc = 1, f1 = 0, f2 = 0;
    if (!at.constant) sigmoid_terms(m.family, at.z, f, fc, f1, f2);
    r.p = gamma + span * f;
    r.q = lambda + span * fc;
    r.pz = span * f1, r.pzz = span * f2;
    r.pl = -f, r.pzl = -f1;
    if (guess_free) r.pf = fc, r.pzf = -f1;
    return r;
  }
  // d' = e^z (sdt) or z (sdt-linear); y = d' / sqrt 2 (2AFC) or d' - c (yes/no).
  const bool two = m.task == Task::TwoInterval;
  const double d = at.constant ? 0 : m.family == Family::SignalDetection ? std::exp(at.z) : at.z;
  const double d1 = at.constant ? 0 : m.family == Family::SignalDetection ? d : 1;
  const double d2 = m.family == Family::SignalDetection ? d1 : 0;
  const double k = two ? core::kSqrtHalf : 1.0, y = k * d - (two ? 0 : nu.fourth);
  double yz = k * d1, yzz = k * d2;
  const double tail = 0.5 * std::erfc(std::abs(y) * core::kSqrtHalf), phi_y = y < 0 ? tail : 1 - tail, phi_minus = y < 0 ? 1 - tail : tail;
  const double density = kInvSqrt2Pi * std::exp(-0.5 * y * y);
  if (density == 0) yz = yzz = 0;  // d' overflowed (or y is far in a tail): P is flat in z there
  const double py = (1 - lambda) * density, pyy = density == 0 ? 0 : -y * py;
  r.p = 0.5 * lambda + (1 - lambda) * phi_y;
  r.q = 0.5 * lambda + (1 - lambda) * phi_minus;
  r.pz = py * yz, r.pzz = pyy * yz * yz + py * yzz;
  r.pl = 0.5 - phi_y, r.pzl = -density * yz;
  if (!two) r.pf = -py, r.pff = pyy, r.pzf = -pyy * yz, r.plf = density;
  return r;
}

bool in_box(const Model& m, const Eigen::Vector4d& w) {
  return w[0] >= m.u_lo[0] && w[0] <= m.u_hi[0] && w[1] >= m.u_lo[1] && w[1] <= m.u_hi[1];
}

template <bool kDerivatives>
double evaluate(const Model& m, const Eigen::Vector4d& w, Eigen::Vector4d* gradient, Eigen::Matrix4d* hessian) {
  if (!in_box(m, w)) return std::numeric_limits<double>::infinity();
  const Nuisance nu = nuisance_at(m, w);
  const double scale = scale_of(m.family, w);
  const Data& data = *m.data;
  double cost = 0;
  Eigen::Vector4d g = Eigen::Vector4d::Zero();
  Eigen::Matrix4d h = Eigen::Matrix4d::Zero();
  for (std::size_t i = 0; i < data.level.size(); ++i) {
    const Location at = location_of(m.family, data.level[i], w, scale);
    const Response r = response_of(m, at, nu);
    const double k = data.k[i], rest = data.n[i] - k;
    // -k log P - (n - k) log Q, with P and Q floored at kEps as the model does (no slope there)
    const bool p_live = k > 0 && r.p >= kEps, q_live = rest > 0 && r.q >= kEps;
    if (k > 0) cost -= k * std::log(p_live ? r.p : kEps);
    if (rest > 0) cost -= rest * std::log(q_live ? r.q : kEps);
    if constexpr (kDerivatives) {
      const double a = (p_live ? -k / r.p : 0) + (q_live ? rest / r.q : 0);
      const double b = (p_live ? k / (r.p * r.p) : 0) + (q_live ? rest / (r.q * r.q) : 0);
      const Eigen::Vector4d dp(r.pz * at.z0, r.pz * at.z1, r.pl * nu.lambda1, r.pf * nu.fourth1);
      Eigen::Matrix4d d2p;  // the upper triangle
      d2p(0, 0) = r.pzz * at.z0 * at.z0 + r.pz * at.z00;
      d2p(0, 1) = r.pzz * at.z0 * at.z1 + r.pz * at.z01;
      d2p(1, 1) = r.pzz * at.z1 * at.z1 + r.pz * at.z11;
      d2p(0, 2) = r.pzl * at.z0 * nu.lambda1;
      d2p(1, 2) = r.pzl * at.z1 * nu.lambda1;
      d2p(0, 3) = r.pzf * at.z0 * nu.fourth1;
      d2p(1, 3) = r.pzf * at.z1 * nu.fourth1;
      d2p(2, 2) = r.pl * nu.lambda2;
      d2p(2, 3) = r.plf * nu.lambda1 * nu.fourth1;
      d2p(3, 3) = r.pff * nu.fourth1 * nu.fourth1 + r.pf * nu.fourth2;
      g += a * dp;
      for (int c = 0; c < 4; ++c)
        for (int row = 0; row <= c; ++row) h(row, c) += a * d2p(row, c) + b * dp[row] * dp[c];
    }
  }
  if (!std::isfinite(cost)) return std::numeric_limits<double>::infinity();
  if constexpr (kDerivatives) {
    for (int c = 0; c < 4; ++c)
      for (int row = c + 1; row < 4; ++row) h(row, c) = h(c, row);
    for (int i : {2, 3})
      if (!(i == 2 ? m.lambda_free : m.fourth_free)) {
        h.row(i).setZero();
        h.col(i).setZero();
        h(i, i) = 1;
      }
    if (!g.allFinite() || !h.allFinite()) return std::numeric_limits<double>::infinity();
    *gradient = g;
    *hessian = h;
  }
  return cost;
}

// The Newton direction -H^-1 g, with H + mu I in place of H until it is positive definite.
Eigen::Vector4d newton_direction(const Eigen::Matrix4d& h, const Eigen::Vector4d& g) {
  Eigen::LLT<Eigen::Matrix4d> llt(h);
  if (llt.info() == Eigen::Success) return -llt.solve(g);
  double mu = 1e-6 * std::max(1.0, h.diagonal().cwiseAbs().maxCoeff());
  for (int tries = 0; tries < 60; ++tries, mu *= 10) {
    llt.compute(h + mu * Eigen::Matrix4d::Identity());
    if (llt.info() == Eigen::Success) return -llt.solve(g);
  }
  return -g;
}

// The box of w, and the longest move of one step per coordinate: a tenth of the box (threshold,
// slope), half a radian of sin^2's angle, a unit of d' for a criterion. A step from a poor start
// stays in its basin instead of leaping to a far one.
struct Box {
  Eigen::Vector4d lo, hi, reach;
};
Box box_of(const Model& m) {
  Box b;
  b.lo = {m.u_lo[0], m.u_lo[1], -kHuge, -kHuge};
  b.hi = {m.u_hi[0], m.u_hi[1], kHuge, kHuge};
  b.reach = {0.1 * (b.hi[0] - b.lo[0]), 0.1 * (b.hi[1] - b.lo[1]), 0.5, m.sdt_yes_no() ? 1.0 : 0.5};
  return b;
}

// A point of the search: w, its cost f, and the cost's gradient and Hessian there.
struct Point {
  Eigen::Vector4d w = Eigen::Vector4d::Zero(), g = Eigen::Vector4d::Zero();
  Eigen::Matrix4d h = Eigen::Matrix4d::Constant(std::numeric_limits<double>::quiet_NaN());
  double f = std::numeric_limits<double>::infinity();
};

bool evaluate_at(const Model& m, const Eigen::Vector4d& w, Point& p) {
  p.w = w;
  p.f = cost_with_derivatives(m, w, p.g, p.h);
  return std::isfinite(p.f);
}

// A backtracking (Armijo) search from `at` along `direction`, capped at the box's reach per
// coordinate and projected into it: false when no step decreases the cost (or the model's own
// decrease is below rounding), else the new point with its derivatives. The full step is
// evaluated with its derivatives at once: it is taken nearly always.
bool line_search(const Model& m, const Point& at, const Eigen::Vector4d& free_g, const Box& b, Eigen::Vector4d direction,
                 const NewtonOptions& o, Point& next) {
  const double longest = (direction.cwiseAbs().array() / b.reach.array()).maxCoeff();
  if (longest > 1) direction /= longest;
  const double slope = free_g.dot(direction), f = at.f;
  if (!(slope < 0) || -0.5 * slope <= o.function_tolerance * std::max(1.0, std::abs(f))) return false;
  const auto step = [&](double t) -> Eigen::Vector4d { return (at.w + t * direction).cwiseMax(b.lo).cwiseMin(b.hi); };
  const auto armijo = [&](const Eigen::Vector4d& w, double c) { return c < f && c <= f + 1e-4 * at.g.dot(w - at.w); };
  if (evaluate_at(m, step(1), next) && armijo(next.w, next.f)) return true;
  double t = 1, best_f = f, c = std::isfinite(next.f) ? next.f : std::numeric_limits<double>::infinity();
  Eigen::Vector4d best_w = at.w;
  for (int halvings = 0; halvings <= 20; ++halvings) {
    if (c < best_f) {
      best_f = c;
      best_w = step(t);
    }
    const double excess = c - f - slope * t;  // back to the quadratic's minimum, within [0.1, 0.5] t
    t = std::isfinite(excess) && excess > 0 ? std::clamp(-slope * t * t / (2 * excess), 0.1 * t, 0.5 * t) : 0.5 * t;
    c = cost_at(m, step(t));
    if (armijo(step(t), c)) return evaluate_at(m, step(t), next);
  }
  if (c < best_f) {
    best_f = c;
    best_w = step(t);
  }
  // At a kink (a level's d' clipped at 0) the slope beyond it is not the gradient's, and no step
  // may meet Armijo's condition though the cost decreases: the best decrease found is taken.
  return best_f < f && evaluate_at(m, best_w, next);
}

// From a stationary point w with curvature h: when h has a negative eigenvalue, the lowest point
// along its eigenvector (either way, halving from the reach of a step); true when it is lower
// than f, with w and f moved there.
bool leave_saddle(const Model& m, const Eigen::Matrix4d& h, const Box& b, Eigen::Vector4d& w, double& f) {
  if (Eigen::LLT<Eigen::Matrix4d>(h).info() == Eigen::Success) return false;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eigen(h);
  if (!(eigen.eigenvalues()[0] < 0)) return false;
  Eigen::Vector4d v = eigen.eigenvectors().col(0);
  v /= (v.cwiseAbs().array() / b.reach.array()).maxCoeff();  // the longest move within reach
  for (double t = 1; t > 1e-6; t *= 0.5)
    for (double sign : {1.0, -1.0}) {
      const Eigen::Vector4d trial = (w + sign * t * v).cwiseMax(b.lo).cwiseMin(b.hi);
      const double c = cost_at(m, trial);
      if (c < f) {
        w = trial;
        f = c;
        return true;
      }
    }
  return false;
}

}  // namespace

Eigen::Vector4d to_search(const Model& m, const double u[4]) {
  double a, b, l, f;
  m.natural(u, a, b, l, f);
  const auto angle = [](double share) { return std::asin(std::sqrt(std::clamp(share, 1e-4, 1 - 1e-4))); };
  Eigen::Vector4d w(u[0], u[1], 0, 0);
  if (m.lambda_free) w[2] = angle((l - m.lmin) / (m.lmax - m.lmin));
  if (m.fourth_free) w[3] = m.sdt_yes_no() ? f : angle(f / m.gmax);
  return w;
}

void natural_of_search(const Model& m, const Eigen::Vector4d& w, double natural[4]) {
  if (!in_box(m, w)) {
    std::fill(natural, natural + 4, std::numeric_limits<double>::quiet_NaN());
    return;
  }
  const Nuisance nu = nuisance_at(m, w);
  natural[0] = m.log_alpha() ? std::exp(w[0]) : w[0];
  natural[1] = m.log_beta() ? std::exp(w[1]) : w[1];
  natural[2] = nu.lambda;
  natural[3] = nu.fourth;
}

double cost_at(const Model& m, const Eigen::Vector4d& w) { return evaluate<false>(m, w, nullptr, nullptr); }

double cost_with_derivatives(const Model& m, const Eigen::Vector4d& w, Eigen::Vector4d& gradient, Eigen::Matrix4d& hessian) {
  return evaluate<true>(m, w, &gradient, &hessian);
}

namespace {

NewtonSummary newton_loop(const Model& m, Eigen::Vector4d& w, const NewtonOptions& o) {
  NewtonSummary s;
  const Box b = box_of(m);
  Point at, next;
  const bool finite = evaluate_at(m, w.cwiseMax(b.lo).cwiseMin(b.hi), at);
  const auto finish = [&](bool converged) {
    w = at.w;
    s.cost = at.f;
    s.hessian = at.h;
    s.converged = converged;
    return s;
  };
  if (!finite) return finish(false);
  for (s.iterations = 0; s.iterations < o.max_iterations; ++s.iterations) {
    // Projected Newton: a threshold or slope at its bound with the gradient pointing out is held.
    Eigen::Vector4d free_g = at.g;
    Eigen::Matrix4d h = at.h;
    for (int i = 0; i < 2; ++i)
      if ((at.w[i] <= b.lo[i] && at.g[i] > 0) || (at.w[i] >= b.hi[i] && at.g[i] < 0)) {
        free_g[i] = 0;
        h.row(i).setZero();
        h.col(i).setZero();
        h(i, i) = 1;
      }
    if (free_g.lpNorm<Eigen::Infinity>() <= o.gradient_tolerance) return finish(true);
    Eigen::Vector4d direction = newton_direction(h, free_g);
    if (!(free_g.dot(direction) < 0)) direction = -free_g;  // rounding: fall back on steepest descent
    // No decrease along Newton's direction (a kink of a clipped d', or rounding): along the
    // steepest one, then, or it is a minimum as far as the arithmetic can tell.
    if (!line_search(m, at, free_g, b, direction, o, next) && !line_search(m, at, free_g, b, -free_g, o, next)) return finish(true);
    if (!std::isfinite(next.f)) return finish(false);
    const double drop = at.f - next.f;
    at = next;
    // Converged: a step's decrease below rounding, or, after many steps, below the relative
    // change Ceres' solvers call convergence (a crawl along a valley that flattens out).
    const double scale = std::max(1.0, std::abs(at.f));
    if (drop <= o.function_tolerance * scale || (s.iterations >= o.crawl_after && drop <= o.crawl_tolerance * scale)) {
      ++s.iterations;
      return finish(true);
    }
  }
  return finish(false);
}

// sdt-linear's d' = max(0, w1 + |x| e^-w0) has a kink where a level's d' is 0. A minimum on it is
// one along the curve w1 = -|x| e^-w0, where the cost is smooth: the level's term is constant
// to second order on both sides. The level nearest a kink (|d'| within `tolerance` of 0, relative
// to 1 + |x| / alpha), or -1.
int kink_at(const Model& m, const Eigen::Vector4d& w, double tolerance) {
  if (m.family != Family::SignalDetectionLinear) return -1;
  int nearest = -1;
  double closest = tolerance;
  for (std::size_t i = 0; i < m.data->level.size(); ++i) {
    const double ratio = std::abs(m.data->level[i]) * std::exp(-w[0]), gap = std::abs(w[1] + ratio) / (1 + ratio);
    if (ratio > 0 && gap <= closest) {
      closest = gap;
      nearest = static_cast<int>(i);
    }
  }
  return nearest;
}

// Newton's method along the kink of a level at |x| = `x`: in (w0, w2, w3), with w1 = -x e^-w0.
NewtonSummary newton_on_kink(const Model& m, double x, Eigen::Vector4d& w, const NewtonOptions& o) {
  NewtonSummary s;
  const auto on_curve = [&](Eigen::Vector4d v) {
    v[1] = -x * std::exp(-v[0]);
    return v;
  };
  w = on_curve(w);
  Eigen::Vector4d g;
  double f = cost_with_derivatives(m, w, g, s.hessian);
  s.cost = f;
  for (s.iterations = 0; std::isfinite(f) && s.iterations < o.max_iterations; ++s.iterations) {
    // The gradient and Hessian along the curve: dw/dw0 = (1, r, 0, 0), d2w/dw0^2 = (0, -r, 0, 0).
    const double r = x * std::exp(-w[0]);
    const Eigen::Matrix4d& h = s.hessian;
    Eigen::Vector4d reduced_g(g[0] + r * g[1], 0, g[2], g[3]);
    Eigen::Matrix4d reduced_h = h;
    reduced_h(0, 0) = h(0, 0) + 2 * r * h(0, 1) + r * r * h(1, 1) - r * g[1];
    for (int k : {2, 3}) reduced_h(0, k) = reduced_h(k, 0) = h(0, k) + r * h(1, k);
    reduced_h.row(1).setZero();
    reduced_h.col(1).setZero();
    reduced_h(1, 1) = 1;
    if (reduced_g.lpNorm<Eigen::Infinity>() <= o.gradient_tolerance) {
      s.converged = true;
      break;
    }
    Eigen::Vector4d direction = newton_direction(reduced_h, reduced_g);
    if (!(reduced_g.dot(direction) < 0)) direction = -reduced_g;
    const double slope = reduced_g.dot(direction);
    double t = 1, f_new = 0;
    Eigen::Vector4d w_new;
    int halvings = 0;
    for (; halvings <= 20; ++halvings, t *= 0.5) {
      w_new = on_curve(w + t * direction);
      f_new = cost_at(m, w_new);
      if (f_new <= f + 1e-4 * t * slope) break;
    }
    if (halvings > 20 || !(f_new < f)) {
      s.converged = true;  // no decrease along the curve: its minimum as far as the arithmetic tells
      break;
    }
    const double drop = f - f_new;
    w = w_new;
    f = cost_with_derivatives(m, w, g, s.hessian);
    s.cost = f;
    if (drop <= o.function_tolerance * std::max(1.0, std::abs(f))) {
      s.converged = true;
      break;
    }
  }
  return s;
}


// Newton's loop, and on from where it stops while its curvature there is negative along some
// direction: a saddle, such as a lapse or guess rate at its bound (where sin^2 is stationary)
// while the cost falls inwards.
NewtonSummary newton_beyond_saddles(const Model& m, Eigen::Vector4d& w, const NewtonOptions& o) {
  NewtonSummary s = newton_loop(m, w, o);
  const Box b = box_of(m);
  for (int round = 0; round < 4 && std::isfinite(s.cost); ++round) {
    double f = s.cost;
    Eigen::Vector4d v = w;
    if (!leave_saddle(m, s.hessian, b, v, f)) break;
    NewtonSummary onwards = newton_loop(m, v, o);
    onwards.iterations += s.iterations;
    if (!(onwards.cost < s.cost)) break;  // a failed evaluation: keep the saddle's point
    s = onwards;
    w = v;
  }
  return s;
}

}  // namespace

NewtonSummary minimise_newton(const Model& m, Eigen::Vector4d& w, const NewtonOptions& o) {
  NewtonSummary s = newton_beyond_saddles(m, w, o);
  // Stopped at a kink, or zigzagging across one without converging: along it, then on from there
  // in case the cost falls off it; at most a few rounds (a fit crosses few kinks on its way).
  for (int round = 0; round < 4 && std::isfinite(s.cost); ++round) {
    const int level = kink_at(m, w, s.converged ? 1e-7 : 1e-2);
    if (level < 0) break;
    Eigen::Vector4d v = w;
    const NewtonSummary along = newton_on_kink(m, std::abs(m.data->level[level]), v, o);
    const double near = o.function_tolerance * std::max(1.0, std::abs(s.cost));
    if (!(along.cost < s.cost - near) && !(along.converged && !s.converged && along.cost <= s.cost + near)) break;
    Eigen::Vector4d u = v;
    const NewtonSummary onwards = newton_beyond_saddles(m, u, o);
    const int iterations = s.iterations + along.iterations + onwards.iterations;
    if (onwards.cost < along.cost) {
      w = u;
      s = onwards;
    } else {
      w = v;
      s = along;
    }
    s.iterations = iterations;
  }
  return s;
}

Eigen::Vector4d natural_scale(const Model& m, const Eigen::Vector4d& w) {
  const Nuisance nu = nuisance_at(m, w);
  return {m.log_alpha() ? std::exp(w[0]) : 1.0, m.log_beta() ? std::exp(w[1]) : 1.0, nu.lambda1, nu.fourth1};
}

}  // namespace ballistic::analysis::detail
