#include "ballistic/analysis/bootstrap.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <thread>
#include <vector>

#include "ballistic/core/random.h"
#include "refitter.h"
#include "reference_fits.h"

namespace ballistic::analysis {
namespace {

// Binomial(n, p) by counting Bernoulli draws (n is a trial count; fractional n rounds).
template <class Rng>
double binomial(Rng& rng, double n, double p) {
  const long count = std::lround(n);
  long k = 0;
  for (long i = 0; i < count; ++i) k += core::uniform_unit(rng) < p;
  return static_cast<double>(k);
}

// A data set like `like` (its counts rounded) drawn from `model`, into `out` (whose storage is
// reused: no allocation once it has the size).
template <class Rng>
void simulate_into(const Data& like, const FitResult& model, Rng& rng, Data& out) {
  out.level = like.level;
  out.n.resize(like.n.size());
  out.k.resize(like.k.size());
  for (std::size_t i = 0; i < like.level.size(); ++i) {
    out.n[i] = std::round(like.n[i]);
    out.k[i] = binomial(rng, out.n[i], model.probability(like.level[i]));
  }
}

Data simulate(const Data& like, const FitResult& model, std::mt19937_64& rng) {
  Data d;
  simulate_into(like, model, rng, d);
  return d;
}

// Runs body(i, state) for i in [0, n) on `threads` threads, each with its own copy of `state`
// (a refitter and a sample buffer, say), made once per thread; body writes only its own slot.
template <class State, class F>
void parallel_for_with(int n, int threads, const State& state, F&& body) {
  threads = std::max(1, std::min(threads, n));
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t)
    pool.emplace_back([&, t] {
      State mine = state;
      for (int i = t; i < n; i += threads) body(i, mine);
    });
  for (auto& th : pool) th.join();
}

// parallel_for_with without per-thread state.
template <class F>
void parallel_for(int n, int threads, F&& f) {
  struct None {};
  parallel_for_with(n, threads, None{}, [&](int i, None&) { f(i); });
}

// The q point of sorted values, interpolated between order statistics.
double quantile_of_sorted(const std::vector<double>& v, double q) {
  const double pos = q * static_cast<double>(v.size() - 1);
  const std::size_t i = static_cast<std::size_t>(std::floor(pos));
  const double w = pos - static_cast<double>(i);
  return i + 1 < v.size() ? v[i] * (1 - w) + v[i + 1] * w : v[i];
}

}  // namespace

Interval percentile_interval(std::vector<double> values, double level) {
  values.erase(std::remove_if(values.begin(), values.end(), [](double x) { return !std::isfinite(x); }), values.end());
  if (values.size() < 10) return {NAN, NAN};
  std::sort(values.begin(), values.end());
  const double lo = 0.5 * (1 - level);
  return {quantile_of_sorted(values, lo), quantile_of_sorted(values, 1 - lo)};
}

namespace {

struct Sample {
  bool ok = false;
  double threshold = 0, alpha = 0, beta = 0, lambda = 0, deviance = 0;
};

// The bootstrap's summary of its samples' refits.
BootstrapResult summarise_samples(const std::vector<Sample>& samples, const FitResult& fitted, const BootstrapOptions& b) {
  BootstrapResult out;
  out.samples = b.samples;
  out.threshold = threshold(fitted, b.target);
  std::vector<double> th, al, be, la;
  for (std::vector<double>* v : {&th, &al, &be, &la}) v->reserve(samples.size());
  int exceed = 0;
  out.threshold_samples.reserve(samples.size());
  for (const Sample& s : samples) {
    out.threshold_samples.push_back(s.ok ? s.threshold : NAN);
    if (!s.ok) continue;
    th.push_back(s.threshold);
    al.push_back(s.alpha);
    be.push_back(s.beta);
    la.push_back(s.lambda);
    exceed += s.deviance >= fitted.deviance;
  }
  out.used = static_cast<int>(th.size());
  if (out.used < 10) throw std::runtime_error("bootstrap: fewer than 10 refits succeeded");
  out.threshold_ci = percentile_interval(std::move(th), b.level);
  out.alpha_ci = percentile_interval(std::move(al), b.level);
  out.beta_ci = percentile_interval(std::move(be), b.level);
  out.lambda_ci = percentile_interval(std::move(la), b.level);
  out.deviance_p = (1.0 + exceed) / (1.0 + out.used);
  return out;
}

void check(const BootstrapOptions& b) {
  if (b.samples < 10) throw std::invalid_argument("bootstrap: need at least 10 samples");
  if (!(b.level > 0 && b.level < 1)) throw std::invalid_argument("bootstrap: interval level must lie in (0, 1)");
}

// Sample i's data set, from its own generator: the same on any number of threads.
void draw_sample(const Data& data, const FitResult& fitted, const BootstrapOptions& b, int i, Data& out) {
  core::SplitMix64 rng(core::derive_seed(b.seed, {static_cast<std::uint64_t>(i) + 1}));
  simulate_into(data, fitted, rng, out);
}

// What one refit leaves, or nothing for a degenerate sample (every response the same, say)
// whose fit fails or never reaches the target.
Sample sample_of(const FitResult& r, const Target& target) {
  if (!r.converged) return {};
  try {
    return {true, threshold(r, target), r.params.alpha, r.params.beta, r.params.lambda, r.deviance};
  } catch (const std::exception&) {
    return {};
  }
}

}  // namespace

BootstrapResult bootstrap(const Data& data, const FitOptions& options, const FitResult& fitted, const BootstrapOptions& b) {
  check(b);
  struct PerThread {
    detail::Refitter refitter;
    Data sample;
  };
  const PerThread prepared{detail::Refitter(data, options, fitted), data};
  std::vector<Sample> samples(b.samples);
  parallel_for_with(b.samples, b.threads, prepared, [&](int i, PerThread& mine) {
    draw_sample(data, fitted, b, i, mine.sample);
    try {
      samples[i] = sample_of(mine.refitter.refit(mine.sample), b.target);
    } catch (const std::exception&) {  // left as a failed sample; nothing may escape a thread
    }
  });
  return summarise_samples(samples, fitted, b);
}

namespace detail {

BootstrapResult line_search_bootstrap(const Data& data, const FitOptions& options, const FitResult& fitted, const BootstrapOptions& b) {
  check(b);
  std::vector<Sample> samples(b.samples);
  parallel_for(b.samples, b.threads, [&](int i) {
    Data d;
    draw_sample(data, fitted, b, i, d);
    try {
      samples[i] = sample_of(line_search_refit(d, options, fitted), b.target);
    } catch (const std::exception&) {
    }
  });
  return summarise_samples(samples, fitted, b);
}

}  // namespace detail

double sign_flip_p(const std::vector<double>& d, std::uint64_t seed) {
  std::vector<double> x;
  for (double v : d)
    if (std::isfinite(v)) x.push_back(v);
  const std::size_t n = x.size();
  if (n < 2) return 1.0;
  double observed = 0;
  for (double v : x) observed += v;
  observed = std::abs(observed) * (1 - 1e-12);  // ties with the observed pattern count
  const bool exact = n <= 20;
  const std::uint64_t patterns = exact ? (std::uint64_t{1} << n) : (std::uint64_t{1} << 20);
  std::mt19937_64 rng(seed);
  std::uint64_t reach = 0;
  for (std::uint64_t p = 0; p < patterns; ++p) {
    double sum = 0;
    if (exact) {
      for (std::size_t i = 0; i < n; ++i) sum += (p >> i) & 1 ? -x[i] : x[i];
    } else {
      std::uint64_t bits = 0;
      for (std::size_t i = 0; i < n; ++i) {
        if (i % 64 == 0) bits = rng();
        sum += (bits >> (i % 64)) & 1 ? -x[i] : x[i];
      }
    }
    reach += std::abs(sum) >= observed;
  }
  return static_cast<double>(reach) / static_cast<double>(patterns);
}

double chi_squared_sf(double x, int df) {
  if (df <= 0) throw std::invalid_argument("chi_squared_sf: df must be positive");
  if (x <= 0) return 1.0;
  // Regularised upper incomplete gamma Q(df/2, x/2): series for small x, continued fraction otherwise.
  const double a = 0.5 * df, z = 0.5 * x;
  const double lg = std::lgamma(a);
  if (z < a + 1) {
    double sum = 1.0 / a, term = sum;
    for (int n = 1; n < 500; ++n) { term *= z / (a + n); sum += term; if (term < sum * 1e-15) break; }
    return std::max(0.0, 1.0 - sum * std::exp(-z + a * std::log(z) - lg));
  }
  double bq = z + 1 - a, c = 1e300, d = 1 / bq, h = d;
  for (int i = 1; i < 500; ++i) {
    const double an = -i * (i - a);
    bq += 2;
    d = an * d + bq; if (std::abs(d) < 1e-300) d = 1e-300;
    c = bq + an / c; if (std::abs(c) < 1e-300) c = 1e-300;
    d = 1 / d;
    const double del = d * c;
    h *= del;
    if (std::abs(del - 1) < 1e-15) break;
  }
  return std::exp(-z + a * std::log(z) - lg) * h;
}

ComparisonResult compare_conditions(const Data& a, const Data& b, const FitOptions& options, const ComparisonOptions& c) {
  if (c.samples < 10) throw std::invalid_argument("comparison: need at least 10 Monte Carlo samples");
  const auto pooled = [](const Data& x, const Data& y) {
    std::vector<double> level = x.level, k = x.k, n = x.n;
    level.insert(level.end(), y.level.begin(), y.level.end());
    k.insert(k.end(), y.k.begin(), y.k.end());
    n.insert(n.end(), y.n.begin(), y.n.end());
    return Data::grouped(level, k, n);
  };
  // The shared model's log-likelihood, evaluated on the two data sets kept apart (pooling
  // merges equal levels, which changes the binomial coefficients but not the fit).
  const auto loglik_on = [](const FitResult& model, const Data& d) {
    double ll = 0;
    for (std::size_t i = 0; i < d.level.size(); ++i) {
      const double p = std::clamp(model.probability(d.level[i]), 1e-12, 1 - 1e-12);
      ll += std::lgamma(d.n[i] + 1) - std::lgamma(d.k[i] + 1) - std::lgamma(d.n[i] - d.k[i] + 1) + d.k[i] * std::log(p) +
            (d.n[i] - d.k[i]) * std::log(1 - p);
    }
    return ll;
  };
  const auto statistic = [&](const Data& x, const Data& y, FitResult* shared, FitResult* fx, FitResult* fy) {
    const FitResult s = fit(pooled(x, y), options), rx = fit(x, options), ry = fit(y, options);
    if (shared) { *shared = s; *fx = rx; *fy = ry; }
    return std::max(0.0, 2 * (rx.loglik + ry.loglik - loglik_on(s, x) - loglik_on(s, y)));
  };
  ComparisonResult out;
  out.lr = statistic(a, b, &out.shared, &out.a, &out.b);
  int free_params = 2;
  if (options.lambda_max > options.lambda_min) ++free_params;
  if (options.task == core::Task::YesNo && options.fixed_gamma < 0) ++free_params;
  out.df = free_params;
  out.p_asymptotic = chi_squared_sf(out.lr, out.df);
  std::vector<double> lr(c.samples, -1.0);
  parallel_for(c.samples, c.threads, [&](int i) {
    std::mt19937_64 rng(core::derive_seed(c.seed, {static_cast<std::uint64_t>(i) + 7}));
    const Data x = simulate(a, out.shared, rng), y = simulate(b, out.shared, rng);
    try { lr[i] = statistic(x, y, nullptr, nullptr, nullptr); } catch (const std::exception&) {}
  });
  int used = 0, exceed = 0;
  for (double v : lr) if (v >= 0) { ++used; exceed += v >= out.lr; }
  out.p_monte_carlo = (1.0 + exceed) / (1.0 + used);
  return out;
}

}  // namespace ballistic::analysis
