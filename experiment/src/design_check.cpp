#include "ballistic/experiment/design_check.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <thread>

#include "ballistic/core/random.h"
#include "ballistic/experiment/report.h"
#include "formatting.h"

namespace ballistic::experiment {
namespace fs = std::filesystem;

namespace {

// One simulated study in a scratch folder: what its report gives the check.
StudyResult simulate_one(StudyConfig config, const Sources& sources, const DesignCheckOptions& o, int study) {
  config.seed = core::derive_seed(o.seed, {static_cast<std::uint64_t>(study)});
  const fs::path dir = fs::temp_directory_path() / ("ballistic-check-" + std::to_string(::getpid()) + "-" + std::to_string(study));
  fs::remove_all(dir);
  struct Scratch {
    fs::path dir;
    ~Scratch() {
      std::error_code ec;
      fs::remove_all(dir, ec);
    }
  } scratch{dir};
  for (int p = 0; p < o.participants; ++p) {
    auto responder = make_simulated_responder(config, p);
    SessionOptions so;
    so.out = dir;
    so.participant = "sim-" + std::to_string(p + 1);
    so.participant_index = p;
    run_session(config, sources, *responder, so);
  }
  ReportOptions ro;
  ro.bootstrap = o.bootstrap;
  ro.seed = config.seed;
  ro.threads = 1;
  const Report report = summarise_study(dir, ro);
  StudyResult r;
  r.index = study;
  for (const ConditionSummary& c : report.conditions)
    r.conditions.push_back({c.group_threshold, c.group_threshold_ci, c.has_planted, c.planted, c.zero, c.n_trials});
  for (const ComparisonSummary& c : report.comparisons) r.comparisons.push_back({c.a, c.b, c.ratio, c.p_threshold, c.ratio_ci});
  return r;
}

// One condition over every study, against the config's tolerances.
ConditionCheck summarise(const StudyConfig& config, const std::vector<StudyResult>& studies, int participants, std::size_t k) {
  ConditionCheck c;
  c.id = config.conditions[k].id;
  c.unit = config.conditions[k].unit();
  double sum = 0, sum2 = 0, trials = 0;
  int covered = 0;
  for (const StudyResult& s : studies) {
    const StudyResult::Condition& r = s.conditions.at(k);
    c.has_truth = r.has_planted;
    c.truth = r.planted;
    trials += r.n_trials;
    if (!std::isfinite(r.group_threshold)) continue;  // the report's group threshold (a shared fit) and its interval
    ++c.fitted;
    sum += r.group_threshold;
    sum2 += r.group_threshold * r.group_threshold;
    covered += r.group_ci[0] <= r.planted && r.planted <= r.group_ci[1];
  }
  c.mean_trials = trials / (static_cast<double>(studies.size()) * participants);
  const double n = c.fitted;
  c.mean = n > 0 ? sum / n : NAN;
  c.sd = n > 1 ? std::sqrt(std::max(0.0, (sum2 - sum * sum / n) / (n - 1))) : NAN;
  c.bias = c.has_truth ? c.mean - c.truth : NAN;
  c.coverage = c.has_truth && n > 0 ? covered / n : NAN;
  const StudyConfig::Tolerances& t = config.check;
  if (c.fitted < static_cast<int>(studies.size()))
    c.failures.push_back(std::to_string(static_cast<int>(studies.size()) - c.fitted) + " of " + std::to_string(studies.size()) +
                         " studies gave no threshold");
  if (!c.has_truth && (std::isfinite(t.max_bias) || t.min_coverage > 0))
    c.failures.push_back("its observer plants no threshold, so max_bias and min_coverage cannot be checked (use observer = \"paper\")");
  if (c.has_truth && !(std::abs(c.bias) <= t.max_bias)) c.failures.push_back(format("bias %.4g exceeds max_bias %.4g", c.bias, t.max_bias));
  if (!(c.sd <= t.max_sd) && std::isfinite(t.max_sd)) c.failures.push_back(format("sd %.4g exceeds max_sd %.4g", c.sd, t.max_sd));
  if (c.has_truth && !(c.coverage >= t.min_coverage))
    c.failures.push_back(format("coverage %.3g is below min_coverage %.3g", c.coverage, t.min_coverage));
  return c;
}

// A condition's planted threshold as a magnitude (NaN without one).
double planted_magnitude(const StudyResult::Condition& c) { return c.has_planted ? std::abs(c.planted - c.zero) : NAN; }

// Comparison j over every study: the ratio's mean and coverage of the planted one, and the power.
ComparisonCheck summarise_comparison(const StudyConfig& config, const std::vector<StudyResult>& studies, std::size_t j) {
  ComparisonCheck c;
  const StudyResult::Comparison& first = studies.front().comparisons.at(j);
  c.a = first.a;
  c.b = first.b;
  const auto condition = [&](const std::string& id) -> const StudyResult::Condition& {
    const auto k = std::find_if(config.conditions.begin(), config.conditions.end(), [&](const Condition& x) { return x.id == id; });
    return studies.front().conditions.at(static_cast<std::size_t>(k - config.conditions.begin()));
  };
  c.truth = planted_magnitude(condition(c.b)) / planted_magnitude(condition(c.a));
  c.has_truth = std::isfinite(c.truth);
  double sum = 0;
  int significant = 0, covered = 0;
  for (const StudyResult& r : studies) {
    const StudyResult::Comparison& s = r.comparisons.at(j);
    if (!std::isfinite(s.ratio)) continue;
    ++c.tested;
    sum += s.ratio;
    significant += s.p_threshold < 0.05;
    covered += s.ratio_ci[0] <= c.truth && c.truth <= s.ratio_ci[1];
  }
  const double n = static_cast<double>(studies.size());
  if (c.tested > 0) c.mean_ratio = sum / c.tested;
  c.power = significant / n;  // a study without a test found nothing
  if (c.has_truth) c.ratio_coverage = covered / n;
  return c;
}

bool tolerances_set(const StudyConfig::Tolerances& t) { return std::isfinite(t.max_bias) || std::isfinite(t.max_sd) || t.min_coverage > 0; }

}  // namespace

bool DesignCheck::ok() const {
  for (const ConditionCheck& c : conditions)
    if (!c.failures.empty()) return false;
  return true;
}

StudyResult simulate_study(const StudyConfig& config, const Sources& sources, const DesignCheckOptions& o, int index) {
  if (o.participants < 1) throw std::invalid_argument("simulate_study: participants must be at least 1");
  if (index < 0) throw std::invalid_argument("simulate_study: index must be 0 or more");
  return simulate_one(config, sources, o, index);
}

std::vector<StudyResult> simulate_studies(const StudyConfig& config, const Sources& sources, const DesignCheckOptions& o) {
  if (o.studies < 2) throw std::invalid_argument("check-design: --studies must be at least 2");
  if (o.participants < 1) throw std::invalid_argument("check-design: --participants must be at least 1");
  if (o.shards < 1 || o.shard < 0 || o.shard >= o.shards) throw std::invalid_argument("check-design: --shard K/N needs 0 <= K < N");
  std::vector<int> mine;
  for (int s = o.shard; s < o.studies; s += o.shards) mine.push_back(s);
  std::vector<StudyResult> studies(mine.size());
  std::atomic<int> next{0}, done{0};
  std::mutex error_mutex;
  std::string error;
  const auto worker = [&] {
    for (int i; (i = next++) < static_cast<int>(mine.size());) {
      try {
        studies[i] = simulate_one(config, sources, o, mine[i]);
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (error.empty()) error = "study " + std::to_string(mine[i] + 1) + ": " + e.what();
      }
      const int d = ++done;
      if (o.on_study) o.on_study(d);
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < std::max(1, std::min<int>(o.threads, static_cast<int>(mine.size()))); ++t) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  if (!error.empty()) throw std::runtime_error(error);
  return studies;
}

DesignCheck summarise_studies(const StudyConfig& config, const std::vector<StudyResult>& studies, int participants) {
  if (studies.empty()) throw std::invalid_argument("check-design: no studies to summarise");
  DesignCheck result;
  result.studies = static_cast<int>(studies.size());
  result.participants = participants;
  result.tolerances_set = tolerances_set(config.check);
  for (std::size_t k = 0; k < config.conditions.size(); ++k) result.conditions.push_back(summarise(config, studies, participants, k));
  for (std::size_t j = 0; j < studies.front().comparisons.size(); ++j) result.comparisons.push_back(summarise_comparison(config, studies, j));
  return result;
}

DesignCheck check_design(const StudyConfig& config, const Sources& sources, const DesignCheckOptions& o) {
  DesignCheckOptions all = o;
  all.shard = 0;
  all.shards = 1;
  return summarise_studies(config, simulate_studies(config, sources, all), o.participants);
}

}  // namespace ballistic::experiment
