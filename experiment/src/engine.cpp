#include "ballistic/experiment/engine.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "ballistic/analysis/summaries.h"
#include "ballistic/core/constants.h"
#include "ballistic/core/hash.h"
#include "ballistic/core/random.h"
#include "ballistic/experiment/condition_data.h"
#include "ballistic/stimulus/perturb.h"

namespace ballistic::experiment {
namespace {

// A catch trial's render mode: the one the conditions use, or, when they use both, either at
// random (a draw only then, so single-mode studies keep their trial sequences).
Render catch_render(const StudyConfig& c, std::mt19937_64& rng) {
  const bool human = std::any_of(c.conditions.begin(), c.conditions.end(), [](const Condition& k) { return k.render == Render::Human; });
  const bool sphere = std::any_of(c.conditions.begin(), c.conditions.end(), [](const Condition& k) { return k.render == Render::Sphere; });
  if (human && sphere) return core::uniform_unit(rng) < 0.5 ? Render::Human : Render::Sphere;
  return sphere ? Render::Sphere : Render::Human;
}

// The gravitational constant a record logs: the error's, or the nominal one.
double logged_gravity(const stimulus::ErrorSpec& spec) {
  return stimulus::traits(spec.variety).gravity ? spec.gravity : core::kGravity;
}

}  // namespace

std::vector<StaircaseSlot> staircase_slots(const StudyConfig& c) {
  std::vector<StaircaseSlot> slots;
  for (std::size_t k = 0; k < c.conditions.size(); ++k) {
    const Condition& cond = c.conditions[k];
    if (!cond.fixed_levels.empty()) continue;
    if (cond.quest) {
      staircase::QuestPlusConfig q = *cond.quest;
      q.seed = core::derive_seed(c.seed, {0x9e57, k});  // the n-best draws
      slots.push_back({static_cast<int>(k), q});
      continue;
    }
    slots.push_back({static_cast<int>(k), cond.staircase});
    if (cond.two_staircases) {
      staircase::StaircaseConfig low = cond.staircase;
      low.start = cond.low_start;
      slots.push_back({static_cast<int>(k), low});
    }
  }
  return slots;
}

stimulus::ErrorSpec trial_spec(const StudyConfig& c, const Condition* k, double level, const stimulus::SourceJump& source) {
  stimulus::ErrorSpec spec = k && level > 0 ? k->error_at(level) : stimulus::ErrorSpec::none();
  spec.deseam = c.deseam;
  if (c.gravity_from_source && stimulus::traits(spec.variety).gravity)  // from this source's own gravity
    spec.gravity += source.com_fit.gravity - core::kGravity;
  return spec;
}

std::vector<double> reachable_levels(const Condition& k) {
  if (!k.fixed_levels.empty()) return k.fixed_levels;
  if (k.quest) return k.quest->stimuli;
  std::vector<double> levels{k.staircase.start};
  if (k.two_staircases) levels.push_back(k.low_start);
  for (int i = 0; i <= 8; ++i) levels.push_back(k.staircase.min_level + (k.staircase.max_level - k.staircase.min_level) * i / 8.0);
  return levels;
}

void check_levels_render(const StudyConfig& c, const Sources& sources) {
  stimulus::Motion out;
  stimulus::StimulusWorkspace workspace;
  for (const Condition& k : c.conditions)
    for (double level : reachable_levels(k)) {
      if (level <= 0) continue;
      for (std::size_t j = 0; j < sources.jumps.size(); ++j) {
        try {
          stimulus::apply_error(sources.jumps[j], trial_spec(c, &k, level, sources.jumps[j]), out, workspace);
        } catch (const std::exception& e) {
          char value[32];
          std::snprintf(value, sizeof value, "%g", level);
          throw std::runtime_error("condition " + k.id + ": level " + value + " " + k.unit() + " on " + sources.names[j] +
                                   " cannot be shown: " + e.what() + " (lower the largest level the condition can reach)");
        }
      }
    }
}

std::uint64_t participant_stream(std::string_view id) { return core::fnv1a64(id); }

std::mt19937_64 trial_rng(std::uint64_t seed, std::uint64_t participant, int index) { return core::participant_rng(seed, participant, index); }

SessionEngine::SessionEngine(const StudyConfig& c, const Sources& sources, std::uint64_t stream)
    : config_(c), sources_(sources), stream_(stream), slots_(staircase_slots(c)) {
  if (sources.jumps.empty()) throw std::invalid_argument("the study has no source motions");
  // The fixed levels, every repeat, in one shuffled queue.
  std::vector<Queued> fixed;
  for (std::size_t k = 0; k < c.conditions.size(); ++k)
    for (int r = 0; r < c.conditions[k].repeats; ++r)
      for (double l : c.conditions[k].fixed_levels) fixed.push_back({static_cast<int>(k), l});
  std::mt19937_64 shuffle(core::derive_seed(c.seed, {stream + 99}));
  for (std::size_t i = fixed.size(); i > 1; --i) std::swap(fixed[i - 1], fixed[core::uniform_below(shuffle, i)]);
  queue_.assign(fixed.begin(), fixed.end());
  slot_put_backs_.assign(slots_.size(), 0);
  std::vector<staircase::Controller> stairs;
  for (const StaircaseSlot& slot : slots_) stairs.emplace_back(slot.config);
  if (!stairs.empty()) interleaver_.emplace(stairs, c.order, core::mix_seed(c.seed + 7 * stream + 1));
}

const PlannedTrial* SessionEngine::next() {
  if (!planned_ && !finished_) plan();
  return planned_ ? &*planned_ : nullptr;
}

// The level of a test trial: from the fixed-level queue (at random while staircases are open
// too) or from the interleaved staircases.
void SessionEngine::pick_test_level(PlannedTrial& t) {
  t.from_queue = !queue_.empty() && (!staircases_open() || core::uniform_unit(rng_) < 0.5);
  if (t.from_queue) {
    t.condition = &config_.conditions[queue_.front().condition];
    t.level = queue_.front().level;
    t.put_backs = queue_.front().put_backs;
    queue_.pop_front();
    return;
  }
  const auto pick = interleaver_->next();
  t.staircase = pick->staircase;
  t.condition = &config_.conditions[slots_[t.staircase].condition];
  t.level = pick->level;
  t.put_backs = slot_put_backs_[t.staircase];
}

// The next trial, drawn from the trial's own generator; none once the schedule is done (after
// training) or the session reached max_trials.
void SessionEngine::plan() {
  const StudyConfig& c = config_;
  const int index = static_cast<int>(records_.size());
  if (index >= c.max_trials) {
    finished_ = true;
    cut_short_ = index >= c.training_trials && !schedule_finished();
    return;
  }
  rng_ = trial_rng(c.seed, stream_, index);
  answer_rng_ = core::answer_rng(c.seed, stream_, index);
  PlannedTrial t;
  t.index = index;
  if (index < c.training_trials) {
    t.kind = core::TrialKind::Training;
    t.condition = &c.conditions[core::uniform_below(rng_, c.conditions.size())];
    // 2AFC: always an error, in one interval (a trial without one has no right answer to practise).
    const bool error = core::uniform_unit(rng_) < c.training_error_fraction || c.task == core::Task::TwoInterval;
    t.level = error ? t.condition->training_level() : 0.0;
  } else if (schedule_finished()) {
    finished_ = true;
    return;
  } else if (c.task == core::Task::YesNo && core::uniform_unit(rng_) < c.catch_proportion) {
    t.kind = core::TrialKind::Catch;
    t.render = catch_render(c, rng_);
    t.put_backs = catch_put_backs_;
  } else {
    pick_test_level(t);
  }
  if (t.condition) t.render = t.condition->render;
  t.source = static_cast<int>(core::uniform_below(rng_, sources_.jumps.size()));
  t.spec = trial_spec(c, t.condition, t.level, sources_.jumps[t.source]);
  if (c.task == core::Task::TwoInterval && t.kind != core::TrialKind::Catch) t.interval_with_error = core::uniform_unit(rng_) < 0.5 ? 1 : 2;
  t.other_source = t.source;
  if (c.different_sources && sources_.jumps.size() > 1)  // any source but this one
    t.other_source = static_cast<int>((t.source + 1 + core::uniform_below(rng_, sources_.jumps.size() - 1)) % sources_.jumps.size());
  planned_ = t;
}

logging::TrialRecord SessionEngine::make_record(const Answer& a, const Presentation& shown) const {
  const StudyConfig& c = config_;
  const PlannedTrial& t = *planned_;
  logging::TrialRecord rec;
  rec.index = t.index;
  rec.block = test_trials_ / c.block_trials;
  rec.condition = t.condition ? t.condition->id : "";
  rec.staircase = t.staircase;
  rec.level = t.level;
  rec.level_unit = t.condition ? t.condition->unit() : "";
  rec.error = std::string(stimulus::variety_name(t.spec.variety));
  rec.error_horizontal = t.spec.horizontal;
  rec.error_vertical = t.spec.vertical;
  rec.error_gravity = logged_gravity(t.spec);
  rec.source = sources_.names[t.source];
  if (t.other_source != t.source) rec.other_source = sources_.names[t.other_source];
  rec.kind = t.kind;
  rec.interval_with_error = t.interval_with_error;
  // A person's answer faster than min_rt is flagged.
  if (a.reshown) rec.fast = a.reaction_time < c.min_rt;
  // Late frames (and with reject_fast, a fast answer) put a test or catch trial back, up to
  // max_put_backs times; then it counts, and its dropped_frames (or fast) flag it.
  const bool late = a.dropped_frames > 0 && c.repeat_dropped;
  const bool rejected = rec.fast.value_or(false) && c.reject_fast;
  rec.put_back = (late || rejected) && t.kind != core::TrialKind::Training && t.put_backs < c.max_put_backs;
  rec.response = a.response;
  rec.positive = a.positive;
  rec.rating = a.rating;
  rec.reaction_time = a.reaction_time;
  rec.dropped_frames = a.dropped_frames;
  rec.started = shown.started;
  rec.ended = shown.ended;
  rec.render = t.render;
  if (a.anticipations) rec.anticipations = a.anticipations;
  rec.reshown = a.reshown;
  rec.achieved_gravity = shown.achieved_gravity;
  rec.frames = a.frames;
  return rec;
}

Step SessionEngine::answer(const Answer& a, const Presentation& shown) {
  if (!next()) throw std::logic_error("SessionEngine::answer: the session is done");
  return settle(make_record(a, shown));
}

Step SessionEngine::replay(const logging::TrialRecord& rec) {
  const PlannedTrial* t = next();
  const auto fail = [&] {
    return std::runtime_error("trial " + std::to_string(rec.index + 1) + " does not replay under this config and seed");
  };
  if (!t) throw fail();
  const std::string& other = sources_.names[t->other_source];
  if (rec.index != t->index || rec.kind != t->kind || rec.staircase != t->staircase ||
      (t->kind == core::TrialKind::Test && rec.level != t->level) || rec.source != sources_.names[t->source] ||
      (rec.render && *rec.render != t->render) || rec.other_source.value_or(sources_.names[t->source]) != other ||
      std::abs(rec.error_gravity - logged_gravity(t->spec)) > 1e-9)
    throw fail();
  return settle(rec);
}

// Hands a test trial's outcome to its controller or queue; true when it counts (not put back).
bool SessionEngine::settle_test(const logging::TrialRecord& rec) {
  const PlannedTrial& t = *planned_;
  if (rec.put_back) {
    if (t.from_queue) {
      queue_.push_back({static_cast<int>(t.condition - config_.conditions.data()), t.level, t.put_backs + 1});
    } else {
      interleaver_->put_back();
      ++slot_put_backs_[t.staircase];
    }
    return false;
  }
  if (!t.from_queue) {
    interleaver_->respond(rec.positive);
    slot_put_backs_[t.staircase] = 0;
  }
  return true;
}

// The trial's outcome into the schedule: a catch trial's answer goes to every controller of its
// render mode (QUEST+ learns the false-alarm rate from it), a test trial's to its own. At the
// end of a block, the running fits may retire converged conditions.
Step SessionEngine::settle(logging::TrialRecord rec) {
  const PlannedTrial& t = *planned_;
  bool counted = false;
  if (t.kind == core::TrialKind::Catch) {
    catch_put_backs_ = rec.put_back ? catch_put_backs_ + 1 : 0;
    if (interleaver_ && !rec.put_back)
      interleaver_->observe(0.0, rec.positive, [&](int slot) { return config_.conditions[slots_[slot].condition].render == t.render; });
  } else if (t.kind == core::TrialKind::Test) {
    counted = settle_test(rec);
  }
  records_.push_back(std::move(rec));
  planned_.reset();
  Step step{records_.back()};
  if (counted && ++test_trials_ % config_.block_trials == 0) {
    step.block_ended = test_trials_ / config_.block_trials;
    retire_converged(step.block_ended);
  }
  return step;
}

analysis::Data SessionEngine::running_fit_data(int k) const {
  TrialRefs so_far;
  for (const logging::TrialRecord& r : records_) so_far.push_back(&r);
  return fit_data(so_far, config_.conditions.at(static_cast<std::size_t>(k)), config_.task);
}

// Running fits at the end of a block: a condition whose threshold interval (at the target d')
// is narrower than its stop width retires its staircases.
void SessionEngine::retire_converged(int block) {
  if (!interleaver_) return;
  const StudyConfig& c = config_;
  for (std::size_t k = 0; k < c.conditions.size(); ++k) {
    const Condition& cond = c.conditions[k];
    if (cond.stop_ci_width <= 0) continue;
    analysis::FitOptions fo;
    fo.family = core::Family::SignalDetection;
    fo.task = c.task;
    analysis::BootstrapOptions bo;
    bo.samples = c.running_fit_bootstrap;
    bo.seed = core::mix_seed(c.seed + 31 * block + k);
    bo.threads = 1;
    bo.target = analysis_target(c.target);
    // No threshold yet (too little data to fit) or no interval: the staircases go on.
    const analysis::ThresholdSummary running = analysis::fitted_threshold(running_fit_data(static_cast<int>(k)), fo, bo);
    if (running.ok && running.ci[1] - running.ci[0] < cond.stop_ci_width)
      for (std::size_t s = 0; s < slots_.size(); ++s)
        if (slots_[s].condition == static_cast<int>(k)) interleaver_->retire(static_cast<int>(s));
  }
}

}  // namespace ballistic::experiment
