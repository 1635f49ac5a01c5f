// Simulated participants: the paper's observer, any observer spec, or the metric observer that
// judges the generated motion itself.
#include <cmath>
#include <memory>

#include "ballistic/analysis/metric.h"
#include "ballistic/core/constants.h"
#include "ballistic/core/normal.h"
#include "ballistic/core/random.h"
#include "ballistic/experiment/session.h"
#include "ballistic/staircase/observer.h"

namespace ballistic::experiment {
namespace {

using staircase::Observer;

class ModelResponder : public Responder {
 public:
  ModelResponder(const StudyConfig& c, int participant) : task_(c.task), rating_(c.rating()) {
    std::mt19937_64 rng = trial_rng(c.seed, participant, -1);
    const double u = std::clamp(core::uniform_unit(rng), 1e-12, 1 - 1e-12);
    const double z = core::normal_quantile(u);  // this participant's sensitivity, in spreads
    const double v = std::clamp(core::uniform_unit(rng), 1e-12, 1 - 1e-12);
    const double criterion = c.criterion + c.criterion_spread * core::normal_quantile(v);  // and criterion
    for (const Condition& k : c.conditions) {
      const SimulatedObserver& observer = observer_of(c, k);
      if (observer.kind == ObserverKind::Paper) {
        // composite: the horizontal line, the more visible part
        const core::PaperCondition pc = k.paper_condition().value_or(core::PaperCondition::HorizontalAcceleration);
        staircase::SignalDetection sd = staircase::paper_observer(pc, c.task, c.observer_spread, z);
        sd.alpha *= planted_scale(c, k);  // d' = intercept + (E / alpha)^beta: thresholds scale with alpha
        sd.criterion = criterion;
        if (c.rating()) for (int i = 0; i < 9; ++i) sd.rating_criteria.push_back(criterion - 2.0 + 0.5 * i);
        observers_.emplace_back(sd);
      } else {
        observers_.push_back(staircase::parse_observer(observer.spec));
      }
    }
    conditions_ = &c.conditions;
  }

  Answer respond(const Stimulus& s, std::mt19937_64& rng) override {
    // A catch trial goes to the first condition's observer of its render mode, at level 0 (that
    // observer's false-alarm rate).
    std::size_t k = 0;
    if (s.condition) k = static_cast<std::size_t>(s.condition - conditions_->data());
    else
      while (k + 1 < conditions_->size() && (*conditions_)[k].render != s.render) ++k;
    const Observer& o = observers_[k];
    // The models see the level, a magnitude: |E| in m/s, or |G' - core::kGravity| in m/s^2 for gravity.
    const double level = s.kind == core::TrialKind::Catch ? 0.0 : s.level;
    const staircase::Response r = o.respond(level, rng);
    Answer a;
    a.positive = r.positive;
    a.rating = rating_ ? std::max(0, r.rating) : -1;
    if (task_ == core::Task::TwoInterval) a.response = r.positive ? std::to_string(s.interval_with_error) : std::to_string(3 - s.interval_with_error);
    else a.response = r.positive ? "error" : "no error";
    a.reaction_time = 0.8;
    return a;
  }

 private:
  core::Task task_;
  bool rating_;
  std::vector<Observer> observers_;
  const std::vector<Condition>* conditions_ = nullptr;
};

// Judges the motion with the paper's section 5 metric: the evidence is how far past its
// thresholds the motion goes (1 = exactly at them), plus internal noise.
class MetricResponder : public Responder {
 public:
  MetricResponder(const StudyConfig& c) : task_(c.task), noise_(c.metric_noise), criterion_(1.0) {}
  Answer respond(const Stimulus& s, std::mt19937_64& rng) override {
    const auto evidence = [&](const stimulus::Motion& m) {
      const analysis::MetricResult r = analysis::evaluate_metric(m);
      const analysis::MetricThresholds t = analysis::MetricThresholds::paper();
      const double g0 = core::kGravity;
      const double g = r.g_eff > g0 ? (r.g_eff - g0) / (t.g_eff_upper - g0) : (r.g_eff - g0) / (t.g_eff_lower - g0);
      const double u = std::clamp(core::uniform_unit(rng), 1e-12, 1 - 1e-12);
      return std::max(std::sqrt(std::max(0.0, r.composite_max)), g) + noise_ * core::normal_quantile(u);
    };
    Answer a;
    a.reaction_time = 0.8;
    if (task_ == core::Task::TwoInterval) {
      const double e_mod = evidence(*s.modified), e_src = evidence(*s.unchanged);
      a.positive = e_mod > e_src;
      a.response = a.positive ? std::to_string(s.interval_with_error) : std::to_string(3 - s.interval_with_error);
    } else {
      a.positive = evidence(*s.modified) > criterion_;
      a.response = a.positive ? "error" : "no error";
    }
    return a;
  }

 private:
  core::Task task_;
  double noise_, criterion_;
};

}  // namespace

std::unique_ptr<Responder> make_simulated_responder(const StudyConfig& c, int participant) {
  if (c.observer.kind == ObserverKind::Metric) return std::make_unique<MetricResponder>(c);
  return std::make_unique<ModelResponder>(c, participant);
}

}  // namespace ballistic::experiment
