#include "data_start.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "ballistic/core/normal.h"

namespace ballistic::analysis::detail {
namespace {

struct Pooled {
  double level, rate, weight;
};

// Rates k / n made non-decreasing in the level by pooling adjacent violators, each pool's rate
// its trials' mean; every level keeps its own entry (with its pool's rate) and weight n.
std::vector<Pooled> monotone_rates(const Data& d) {
  struct Block {
    double k, n;
    std::size_t count;
  };
  std::vector<Block> blocks;
  for (std::size_t i = 0; i < d.level.size(); ++i) {
    blocks.push_back({d.k[i], d.n[i], 1});
    while (blocks.size() > 1 && blocks[blocks.size() - 2].k / blocks[blocks.size() - 2].n > blocks.back().k / blocks.back().n) {
      const Block last = blocks.back();
      blocks.pop_back();
      blocks.back().k += last.k;
      blocks.back().n += last.n;
      blocks.back().count += last.count;
    }
  }
  std::vector<Pooled> out;
  std::size_t i = 0;
  for (const Block& b : blocks)
    for (std::size_t j = 0; j < b.count; ++j, ++i) out.push_back({d.level[i], b.k / b.n, d.n[i]});
  return out;
}

// The family's standard scale at a rate p (lapse lambda, guess rate or criterion `fourth`): the
// quantile of F for the sigmoids (the Gumbel's for the Weibull), log d' for sdt, d' for
// sdt-linear. False where p lies within 2 % of the function's floor or ceiling, or d' is at most
// 0.05.
bool standard_scale(const Model& m, double p, double lambda, double fourth, double& z) {
  if (!is_sdt(m.family)) {
    const double gamma = m.task == Task::TwoInterval ? 0.5 : fourth;
    const double f = (p - gamma) / (1 - gamma - lambda);
    if (!(f > 0.02 && f < 0.98)) return false;
    switch (m.family) {
      case Family::CumulativeNormal: z = core::normal_quantile(f); break;
      case Family::Logistic: z = std::log(f / (1 - f)); break;
      default: z = std::log(-std::log1p(-f)); break;  // gumbel, and weibull in log level
    }
    return true;
  }
  const double core = (p - 0.5 * lambda) / (1 - lambda);
  if (!(core > 0.02 && core < 0.98)) return false;
  const double y = core::normal_quantile(core);
  const double d = m.task == Task::TwoInterval ? std::sqrt(2.0) * y : y + fourth;
  if (!(d > 0.05)) return false;  // at chance: d' clipped at 0 tells nothing of the line
  z = m.family == Family::SignalDetectionLinear ? d : std::log(d);
  return true;
}

}  // namespace

bool data_start(const Model& m, double u[4]) {
  double a, b, lambda, fourth;
  m.natural(u, a, b, lambda, fourth);
  const bool log_level = m.log_alpha() && m.family != Family::SignalDetectionLinear;
  double sw = 0, st = 0, sz = 0, stt = 0, stz = 0;
  int used = 0;
  for (const Pooled& p : monotone_rates(*m.data)) {
    double z = 0;
    if ((m.log_alpha() && !(p.level > 0)) || !standard_scale(m, p.rate, lambda, fourth, z)) continue;
    const double t = log_level ? std::log(p.level) : p.level;
    sw += p.weight, st += p.weight * t, sz += p.weight * z, stt += p.weight * t * t, stz += p.weight * t * z;
    ++used;
  }
  const double spread = stt - st * st / std::max(sw, 1e-300);
  if (used < 2 || !(spread > 0)) return false;
  const double slope = (stz - st * sz / sw) / spread, intercept = (sz - slope * st) / sw;
  if (!(slope > 0) || !std::isfinite(intercept)) return false;
  double u0 = 0, u1 = 0;
  if (m.family == Family::SignalDetectionLinear) {  // d' = beta + x / alpha
    u0 = -std::log(slope);
    u1 = intercept;
  } else if (core::traits(m.family).width) {  // z = (x - alpha) / beta
    u0 = -intercept / slope;
    u1 = -std::log(slope);
  } else {  // z = beta (log x - log alpha): weibull, sdt
    u0 = -intercept / slope;
    u1 = std::log(slope);
  }
  u[0] = std::clamp(u0, m.u_lo[0], m.u_hi[0]);
  u[1] = std::clamp(u1, m.u_lo[1], m.u_hi[1]);
  return true;
}

}  // namespace ballistic::analysis::detail
