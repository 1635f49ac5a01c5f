#include "ballistic/staircase/quest_plus.h"

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <thread>

#include <Eigen/Core>

#include "ballistic/core/names.h"
#include "ballistic/core/normal.h"
#include "ballistic/core/random.h"

namespace ballistic::staircase {

namespace {
constexpr core::NameTable<WeibullScale, 3> kScaleNames{
    {{WeibullScale::Linear, "linear"}, {WeibullScale::Log10, "log10"}, {WeibullScale::Decibel, "dB"}}};
constexpr core::NameTable<QuestSelection, 3> kSelectionNames{{{QuestSelection::MinEntropy, "min-entropy"},
                                                               {QuestSelection::MinNEntropy, "min-n-entropy"},
                                                               {QuestSelection::MinVariance, "min-variance"}}};

constexpr long long kTwoThreadPairs = 1LL << 20;

// -p log p, 0 at p = 0.
double plogp(double p) { return p > 0 ? -p * std::log(p) : 0.0; }

// A cell's sigmoid in core's terms: its family and (alpha, beta). A Weibull on the log10 or dB
// scale is the Gumbel of the log level.
struct Sigmoid {
  core::Family family;
  double alpha, beta;
};
Sigmoid sigmoid_of(const QuestPlusConfig& c, double t, double b) {
  if (c.family != core::Family::Weibull || c.scale == WeibullScale::Linear) return {c.family, t, b};
  return {core::Family::Gumbel, t, (c.scale == WeibullScale::Log10 ? 1.0 : 20.0) / (b * std::log(10.0))};
}

// P(positive) and P(negative) of one cell at x, each computed without cancellation.
std::array<double, 2> likelihoods(const QuestPlusConfig& c, double x, const std::array<double, 4>& cell) {
  const auto [t, b, g, d] = cell;
  if (c.family == core::Family::SignalDetectionLinear) {
    const double dprime = core::sdt_dprime(1 / b, 1.0, t, x);
    return {core::sdt_probability(core::Task::YesNo, dprime, g, d), core::sdt_probability(core::Task::YesNo, dprime, g, d, true)};
  }
  const Sigmoid s = sigmoid_of(c, t, b);
  return core::psychometric_and_complement(s.family, s.alpha, s.beta, g, d, x);
}

// The level where a cell's P(positive) (or d') reaches the config's target.
double target_level(const QuestPlusConfig& c, const std::array<double, 4>& cell) {
  const auto [t, b, g, d] = cell;
  if (c.family == core::Family::SignalDetectionLinear) return std::max(0.0, (c.target_dprime - t) / b);
  const Sigmoid s = sigmoid_of(c, t, b);
  return core::sigmoid_inverse(s.family, s.alpha, s.beta, (c.target_probability - g) / (1 - g - d));
}

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

void check_grid(const ParameterGrid& g, const std::string& name, double lo, double hi, bool open_lo) {
  if (g.values.empty()) throw std::invalid_argument("quest+ " + name + ": give at least one value");
  for (double v : g.values)
    if (!std::isfinite(v) || v < lo || v > hi || (open_lo && v == lo))
      throw std::invalid_argument("quest+ " + name + ": " + num(v) + " lies outside " + (open_lo ? "(" : "[") + num(lo) + ", " +
                                  num(hi) + "]");
  if (!g.prior.empty()) {
    if (g.prior.size() != g.values.size())
      throw std::invalid_argument("quest+ " + name + " prior: give one weight per value (" + std::to_string(g.values.size()) + ")");
    double sum = 0;
    for (double w : g.prior) {
      if (!std::isfinite(w) || w < 0) throw std::invalid_argument("quest+ " + name + " prior: weights must be finite and >= 0");
      sum += w;
    }
    if (!(sum > 0)) throw std::invalid_argument("quest+ " + name + " prior: the weights sum to 0");
  }
}

}  // namespace

core::Family parse_quest_family(std::string_view s) {
  if (s == "sdt-line") return core::Family::SignalDetectionLinear;  // QUEST+'s name of the paper's line
  const core::Family f = core::parse_family(s);
  if (f == core::Family::SignalDetection) throw std::invalid_argument("quest+ model 'sdt' is not a QUEST+ model (sdt-linear is)");
  return f;
}
std::string_view weibull_scale_name(WeibullScale s) { return core::name_of(kScaleNames, s); }
WeibullScale parse_weibull_scale(std::string_view s) { return core::parse_name(kScaleNames, s, "weibull scale"); }
std::string_view quest_selection_name(QuestSelection s) { return core::name_of(kSelectionNames, s); }
QuestSelection parse_quest_selection(std::string_view s) { return core::parse_name(kSelectionNames, s, "quest+ selection"); }

std::array<std::string_view, 4> quest_parameter_names(core::Family family) {
  if (core::traits(family).sdt) return {"intercept", "slope", "criterion", "lapse"};
  return {"threshold", "slope", "guess", "lapse"};
}

std::vector<double> linear_grid(double first, double last, int count) {
  if (count < 1) throw std::invalid_argument("grid: count must be at least 1");
  std::vector<double> v(count);
  for (int i = 0; i < count; ++i) v[i] = count == 1 ? first : first + (last - first) * i / (count - 1);
  return v;
}

void QuestPlusConfig::validate() const {
  if (stimuli.empty()) throw std::invalid_argument("quest+ stimuli: give at least one level");
  for (std::size_t i = 0; i < stimuli.size(); ++i) {
    if (!std::isfinite(stimuli[i])) throw std::invalid_argument("quest+ stimuli: levels must be finite");
    if (i > 0 && !(stimuli[i] > stimuli[i - 1])) throw std::invalid_argument("quest+ stimuli: levels must ascend strictly");
  }
  if (family == core::Family::SignalDetection) throw std::invalid_argument("quest+ model: sdt is not a QUEST+ model (sdt-linear is)");
  const auto names = quest_parameter_names(family);
  const bool sdt = core::traits(family).sdt;
  const bool linear_weibull = family == core::Family::Weibull && scale == WeibullScale::Linear;
  if (linear_weibull && stimuli.front() < 0) throw std::invalid_argument("quest+ stimuli: a linear Weibull needs levels >= 0");
  if (sdt && stimuli.front() < 0) throw std::invalid_argument("quest+ stimuli: sdt-linear levels are magnitudes (>= 0)");
  const double inf = INFINITY;
  check_grid(threshold, std::string(names[0]), linear_weibull ? 0.0 : -inf, inf, linear_weibull);
  check_grid(slope, "slope", 0.0, inf, true);
  check_grid(guess, std::string(names[2]), sdt ? -inf : 0.0, sdt ? inf : 1.0, false);
  check_grid(lapse, "lapse", 0.0, 0.5, false);
  if (*std::max_element(lapse.values.begin(), lapse.values.end()) <= 0)
    throw std::invalid_argument("quest+ lapse: give a rate above 0, or a single wrong answer can rule out every cell");
  if (sdt) {
    if (!(target_dprime > 0)) throw std::invalid_argument("quest+ target_dprime: must be positive");
  } else {
    const double g = *std::max_element(guess.values.begin(), guess.values.end());
    const double d = *std::max_element(lapse.values.begin(), lapse.values.end());
    if (!(target_probability > g && target_probability < 1 - d))
      throw std::invalid_argument("quest+ target_probability: must lie above every guess rate and below 1 minus every lapse rate");
  }
  if (best_n < 1) throw std::invalid_argument("quest+ best_n: must be at least 1");
  if (max_repeats < 0) throw std::invalid_argument("quest+ max_repeats: must be >= 0");
  if (max_trials < 0) throw std::invalid_argument("quest+ max_trials: must be >= 0");
  if (!(stop_sd >= 0) || !std::isfinite(stop_sd)) throw std::invalid_argument("quest+ stop_sd: must be >= 0");
  if (min_trials < 0) throw std::invalid_argument("quest+ min_trials: must be >= 0");
  if (max_trials == 0 && stop_sd == 0) throw std::invalid_argument("quest+: give max_trials or stop_sd, or it never finishes");
  if (threads != 1 && threads != 2) throw std::invalid_argument("quest+ threads: 1 or 2");
  double cells = 1;
  for (const ParameterGrid* g : axes()) cells *= static_cast<double>(g->values.size());
  if (cells * static_cast<double>(stimuli.size()) > 4e8) throw std::invalid_argument("quest+: more than 4e8 (stimulus, cell) pairs");
}

QuestPlus::QuestPlus(QuestPlusConfig config) : config_(std::move(config)), rng_(config_.seed) {
  config_.validate();
  const auto axes = config_.axes();
  for (int a = 0; a < 4; ++a) sizes_[a] = static_cast<int>(axes[a]->values.size());
  cells_ = sizes_[0] * sizes_[1] * sizes_[2] * sizes_[3];
  const int ns = static_cast<int>(config_.stimuli.size());
  const std::size_t pairs = static_cast<std::size_t>(ns) * cells_;
  auto tables = std::make_shared<Tables>();
  tables->positive.resize(pairs);
  tables->negative.resize(pairs);
  tables->conditional.resize(pairs);
  tables->target_level.resize(cells_);
  posterior_.resize(cells_);
  int cell = 0;
  for (int i0 = 0; i0 < sizes_[0]; ++i0)
    for (int i1 = 0; i1 < sizes_[1]; ++i1)
      for (int i2 = 0; i2 < sizes_[2]; ++i2)
        for (int i3 = 0; i3 < sizes_[3]; ++i3, ++cell) {
          const std::array<int, 4> idx{i0, i1, i2, i3};
          const std::array<double, 4> v = cell_values(idx);
          double prior = 1;
          for (int a = 0; a < 4; ++a) prior *= axes[a]->prior.empty() ? 1.0 : axes[a]->prior[idx[a]];
          posterior_[cell] = prior;
          tables->target_level[cell] = target_level(config_, v);
          for (int s = 0; s < ns; ++s) {
            const auto [p1, p0] = likelihoods(config_, config_.stimuli[s], v);
            const std::size_t k = static_cast<std::size_t>(s) * cells_ + cell;
            tables->positive[k] = p1;
            tables->negative[k] = p0;
            tables->conditional[k] = plogp(p1) + plogp(p0);
          }
        }
  const double sum = std::accumulate(posterior_.begin(), posterior_.end(), 0.0);
  if (!(sum > 0)) throw std::invalid_argument("quest+ prior: every cell has weight 0");
  for (double& p : posterior_) p /= sum;
  tables_ = std::move(tables);
  weighted_target_.resize(cells_);
  off_grid_.resize(cells_);
  scores_.resize(ns);
  order_.resize(ns);
  summarise_target();
  choose_next();
}

std::array<double, 4> QuestPlus::cell_values(const std::array<int, 4>& idx) const {
  const auto axes = config_.axes();
  return {axes[0]->values[idx[0]], axes[1]->values[idx[1]], axes[2]->values[idx[2]], axes[3]->values[idx[3]]};
}

double QuestPlus::probability(double x, const std::array<double, 4>& cell) const { return likelihoods(config_, x, cell)[0]; }

void QuestPlus::update(bool positive) {
  take(level(), next_, positive, true);
}

void QuestPlus::observe(double level, bool positive) {
  if (!std::isfinite(level) || level < 0) throw std::invalid_argument("quest+ observe: the level must be finite and >= 0");
  const auto it = std::find(config_.stimuli.begin(), config_.stimuli.end(), level);
  take(level, it == config_.stimuli.end() ? -1 : static_cast<int>(it - config_.stimuli.begin()), positive, false);
}

void QuestPlus::take(double level, int s, bool positive, bool presented) {
  // Each cell's likelihood of the response: a row of the tables on the grid, else the formula's,
  // once into the scratch row.
  const double* likelihood;
  if (s >= 0) {
    likelihood = (positive ? tables_->positive : tables_->negative).data() + static_cast<std::size_t>(s) * cells_;
  } else {
    std::array<int, 4> idx{};
    for (int cell = 0; cell < cells_; ++cell) {
      off_grid_[cell] = likelihoods(config_, level, cell_values(idx))[positive ? 0 : 1];
      for (int a = 3; a >= 0 && ++idx[a] == sizes_[a]; --a) idx[a] = 0;
    }
    likelihood = off_grid_.data();
  }
  // Two passes, so that a response no cell allows changes nothing.
  double sum = 0;
  for (int cell = 0; cell < cells_; ++cell) sum += posterior_[cell] * likelihood[cell];
  if (!(sum > 0))
    throw std::domain_error("quest+: a " + std::string(positive ? "positive" : "negative") + " response at level " +
                            std::to_string(level) + " has probability 0 in every cell of the grid");
  for (int cell = 0; cell < cells_; ++cell) posterior_[cell] = posterior_[cell] * likelihood[cell] / sum;
  history_.push_back({level, positive, presented});
  if (presented) {
    ++trials_;
    repeat_count_ = s == last_presented_ ? repeat_count_ + 1 : 1;
    last_presented_ = s;
  }
  summarise_target();
  choose_next();
}

void QuestPlus::summarise_target() {
  double m = 0, m2 = 0;
  for (int c = 0; c < cells_; ++c) {
    const double t = tables_->target_level[c];
    weighted_target_[c] = posterior_[c] * t;
    m += weighted_target_[c];
    m2 += weighted_target_[c] * t;
  }
  target_mean_ = m;
  target_sq_mean_ = m2;
  target_sd_ = std::sqrt(std::max(0.0, m2 - m * m));
}

bool QuestPlus::finished() const {
  if (config_.max_trials > 0 && trials_ >= config_.max_trials) return true;
  return config_.stop_sd > 0 && trials_ >= config_.min_trials && target_sd_ < config_.stop_sd;
}

// Expected entropy less H(posterior): sum_cells p h(s, cell) - H_binary(P(positive | s)).
void QuestPlus::entropy_scores(int first, int last, double* out) const {
  const Eigen::Map<const Eigen::VectorXd> post(posterior_.data(), cells_);
  for (int s = first; s < last; ++s) {
    const std::size_t row = static_cast<std::size_t>(s) * cells_;
    const double p1 = Eigen::Map<const Eigen::VectorXd>(tables_->positive.data() + row, cells_).dot(post);
    const double h = Eigen::Map<const Eigen::VectorXd>(tables_->conditional.data() + row, cells_).dot(post);
    const double q1 = std::clamp(p1, 0.0, 1.0);
    out[s] = h - (plogp(q1) + plogp(1 - q1));
  }
}

// Expected posterior variance of the target level T: E[T^2] - sum_r A_r^2 / P_r, where
// P_r = sum p L_r and A_r = sum p L_r T (the positive response's from the table, the negative's
// as the rest).
void QuestPlus::variance_scores(int first, int last, double* out) const {
  const Eigen::Map<const Eigen::VectorXd> post(posterior_.data(), cells_);
  const Eigen::Map<const Eigen::VectorXd> weighted(weighted_target_.data(), cells_);
  for (int s = first; s < last; ++s) {
    const Eigen::Map<const Eigen::VectorXd> l1(tables_->positive.data() + static_cast<std::size_t>(s) * cells_, cells_);
    const double p1 = l1.dot(post), a1 = l1.dot(weighted);
    const double p0 = 1 - p1, a0 = target_mean_ - a1;
    out[s] = target_sq_mean_ - (p1 > 0 ? a1 * a1 / p1 : 0.0) - (p0 > 0 ? a0 * a0 / p0 : 0.0);
  }
}

void QuestPlus::score_stimuli(int first, int last) {
  if (config_.selection == QuestSelection::MinVariance) variance_scores(first, last, scores_.data());
  else entropy_scores(first, last, scores_.data());
}

void QuestPlus::choose_next() {
  const int ns = static_cast<int>(config_.stimuli.size());
  if (config_.threads == 2 && static_cast<long long>(ns) * cells_ >= kTwoThreadPairs && ns > 1) {
    std::thread other([this, ns] { score_stimuli(ns / 2, ns); });
    score_stimuli(0, ns / 2);
    other.join();
  } else {
    score_stimuli(0, ns);
  }
  if (config_.selection != QuestSelection::MinNEntropy) {
    next_ = static_cast<int>(std::min_element(scores_.begin(), scores_.end()) - scores_.begin());
    return;
  }
  std::iota(order_.begin(), order_.end(), 0);
  std::stable_sort(order_.begin(), order_.end(), [&](int a, int b) { return scores_[a] < scores_[b]; });
  const auto barred = [&](int s) { return config_.max_repeats > 0 && s == last_presented_ && repeat_count_ >= config_.max_repeats; };
  const int n = std::min(config_.best_n, ns);
  // The n best less a barred one; draw among them (or take the best allowed beyond them).
  int allowed = 0;
  for (int i = 0; i < n; ++i)
    if (!barred(order_[i])) order_[allowed++] = order_[i];
  if (allowed == 0) {
    for (int i = n; i < ns && allowed == 0; ++i)
      if (!barred(order_[i])) order_[allowed++] = order_[i];
    next_ = allowed ? order_[0] : last_presented_;
    return;
  }
  next_ = order_[core::uniform_below(rng_, static_cast<std::uint64_t>(allowed))];
}

std::vector<double> QuestPlus::expected_entropies() const {
  std::vector<double> out(config_.stimuli.size());
  entropy_scores(0, static_cast<int>(out.size()), out.data());
  const double h = entropy();
  for (double& v : out) v += h;
  return out;
}

std::vector<double> QuestPlus::expected_level_variances() const {
  std::vector<double> out(config_.stimuli.size());
  variance_scores(0, static_cast<int>(out.size()), out.data());
  return out;
}

double QuestPlus::entropy() const {
  double h = 0;
  for (double p : posterior_) h += plogp(p);
  return h;
}

QuestEstimate QuestPlus::estimate() const {
  QuestEstimate e;
  const auto axes = config_.axes();
  std::array<double, 4> m{}, m2{};
  int best = 0;
  std::array<int, 4> idx{}, best_idx{};
  for (int c = 0; c < cells_; ++c) {
    const double p = posterior_[c];
    for (int a = 0; a < 4; ++a) {
      const double v = axes[a]->values[idx[a]];
      m[a] += p * v;
      m2[a] += p * v * v;
    }
    if (p > posterior_[best]) { best = c; best_idx = idx; }
    for (int a = 3; a >= 0 && ++idx[a] == sizes_[a]; --a) idx[a] = 0;
  }
  for (int a = 0; a < 4; ++a)
    e.parameters[a] = {m[a], axes[a]->values[best_idx[a]], std::sqrt(std::max(0.0, m2[a] - m[a] * m[a]))};
  e.level = {target_mean_, tables_->target_level[best], target_sd_};  // kept by summarise_target
  e.entropy = entropy();
  return e;
}

QuestPlus QuestPlus::replay(QuestPlusConfig config, const std::vector<QuestObservation>& history) {
  QuestPlus q(std::move(config));
  for (std::size_t i = 0; i < history.size(); ++i) {
    const QuestObservation& o = history[i];
    if (!o.presented) {
      q.observe(o.level, o.positive);
      continue;
    }
    if (o.level != q.level())
      throw std::invalid_argument("quest+ replay: trial " + std::to_string(q.trials() + 1) + " was at level " + std::to_string(o.level) +
                                  ", the controller chooses " + std::to_string(q.level()));
    q.update(o.positive);
  }
  return q;
}

}  // namespace ballistic::staircase
