// A study described in TOML: task, source motions, conditions with their staircases, training,
// breaks, display, and the simulated observer. Every key is checked: unknown keys and bad values
// are refused with "FILE:LINE: key: problem".
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "ballistic/core/constants.h"
#include "ballistic/core/paper.h"
#include "ballistic/core/psychometric.h"
#include "ballistic/core/trial.h"
#include "ballistic/staircase/interleave.h"
#include "ballistic/staircase/quest_plus.h"
#include "ballistic/staircase/staircase.h"
#include "ballistic/stimulus/perturb.h"

namespace ballistic::experiment {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

using core::Render;

// How a participant answers ([task] response):
//   YesNo            E or N.
//   Rating           the paper's one 0-9 scale: 0 most confident an error is present, 9 most
//                    confident it is not; 0-4 counts as "error".
//   YesNoConfidence  E or N, then how sure, 1 (guessing) to 5 (certain), for that answer; logged
//                    on the 0-9 scale (E with confidence k is 5 - k, N with k is 4 + k).
//   TwoInterval      1 or 2 (the 2AFC task's only scheme).
enum class ResponseScheme { YesNo, Rating, YesNoConfidence, TwoInterval };
const char* response_scheme_name(ResponseScheme s);

// Who answers for a simulated participant ([simulation] observer, or a condition's observer):
// the paper's observer (Table 1's lines, as planted), the metric observer (judges the generated
// motion by the paper's section 5; for a whole study only), or an observer spec as
// `staircase-sim --observer` takes it.
enum class ObserverKind { Paper, Metric, Spec };
struct SimulatedObserver {
  ObserverKind kind = ObserverKind::Paper;
  std::string spec;  // kind Spec: the spec, checked at load
};

// Before a person's first trial the display is checked (display::check_timing): Warn says on
// stderr when it cannot present the content rate, Refuse stops there, Off skips the check.
enum class TimingPolicy { Warn, Refuse, Off };
const char* timing_policy_name(TimingPolicy p);  // "warn", "refuse", "off"

// Where a study's thresholds are read: a probability of a correct answer (2AFC; lapses
// included), or a sensitivity d' (lapses left out; yes/no's is free of each participant's
// criterion). Unless the config sets one, the design implies it: in 2AFC the probability its
// staircases converge on (1-up-3-down with equal steps: 0.794) or QUEST+'s target, 0.75 with
// fixed levels only; in yes/no the paper's d' = 0.25.
struct ThresholdTarget {
  bool probability = false;  // false: `value` is a d'
  double value = core::kPaperTargetDprime;
  std::string why;           // for the report: "the 1-up-3-down staircases' convergence point", say
  // The d' of the target in `task` (2AFC: sqrt 2 Phi^-1(p)); a yes/no probability has none (NaN).
  double dprime(core::Task task) const;
};

// Why p cannot be the probability a study of `task` reads its thresholds at (yes/no reads a d';
// a 2AFC probability of a correct answer lies in (0.5, 1)), or "" when it can.
std::string target_probability_problem(core::Task task, double p);

struct Condition {
  std::string id;
  stimulus::ErrorVariety variety = stimulus::ErrorVariety::Horizontal;
  int sign = +1;             // +1: acceleration / gravity decreased; -1: deceleration / increased
  Render render = Render::Human;
  // Levels are magnitudes, so a study's staircases are bounded to [0, 5] unless it says otherwise.
  staircase::StaircaseConfig staircase = [] {
    staircase::StaircaseConfig s;
    s.min_level = 0.0;
    s.max_level = 5.0;
    return s;
  }();
  // method = "quest+": QUEST+ picks the levels instead of the staircase (levels are the grid's
  // stimuli, magnitudes in the condition's unit).
  std::optional<staircase::QuestPlusConfig> quest;
  bool two_staircases = false;  // one starting high (start) and one low (low_start)
  double low_start = 0;
  double stop_ci_width = 0;     // > 0: stop once the running fit's interval is this narrow
  std::optional<SimulatedObserver> observer;  // simulation: this condition's observer (none: the study's)
  double threshold_scale = 1.0; // simulation: the paper observer's thresholds here are this many times Table 2's
  std::vector<double> fixed_levels;  // method of constant stimuli instead of a staircase
  int repeats = 0;                   // with fixed_levels: trials per level
  // A composite error's components per unit of level: `composite = { horizontal = 1.0,
  // vertical = 0.5 }` makes level 0.4 add 0.4 m/s horizontally and 0.2 m/s vertically (times the
  // direction's sign). Default: both 1, the paper's equal parts.
  double composite_horizontal = 1.0, composite_vertical = 1.0;

  // The level of training trials with an error: plainly visible (the staircase's start, the
  // largest fixed level or QUEST+ stimulus).
  double training_level() const;

  // The error spec for a staircase level (a magnitude, >= 0): of the value signed_value(level),
  // a composite's parts scaled by composite_horizontal and composite_vertical.
  stimulus::ErrorSpec error_at(double level) const;
  // The level in Table 2's terms: signed m/s, or the effective constant in m/s^2.
  double signed_value(double level) const;
  // Its inverse, keeping the sign: a value on the other side of no error (an interval's end,
  // say) gives a negative level.
  double level_of(double signed_value) const { return (signed_value - this->signed_value(0.0)) * sign; }
  const char* unit() const { return stimulus::traits(variety).unit.data(); }  // the table's literal, NUL-terminated
  // The paper's Table 1 condition it matches, or none (composite errors).
  std::optional<core::PaperCondition> paper_condition() const;
};

struct StudyConfig {
  std::filesystem::path path;
  std::string text;             // the file as read
  std::string name = "study";
  std::string completion_url;   // where the participant's page sends a participant at the end (empty: nowhere)
  std::uint64_t seed = 1;
  core::Task task = core::Task::YesNo;
  ResponseScheme response = ResponseScheme::YesNo;
  bool rating() const { return response == ResponseScheme::Rating || response == ResponseScheme::YesNoConfidence; }
  double min_rt = 0.2;          // s: a person's faster answers are flagged (fast) ...
  bool reject_fast = false;     // ... and with this, put back like a trial with late frames
  double catch_proportion = 0.3;  // yes/no: unchanged motions mixed in
  // [task] intervals (2AFC): "same-source" (default) shows one source jump in both intervals,
  // with and without the error, so the two can be compared frame by frame; "different-sources"
  // shows another source jump, drawn at random, in the interval without the error, so that only
  // the motion's physics tells them apart.
  bool different_sources = false;
  std::vector<int> builtin_motions;           // 1-7
  std::vector<std::filesystem::path> motion_files;
  // [motions] deseam: where a vertical or gravity error's landing seam is closed (see
  // stimulus::Deseam): "paper" (default, the appendix's stimuli) or "after-landing".
  stimulus::Deseam deseam = stimulus::Deseam::Paper;
  // [motions] gravity_levels: a gravity condition's level is |G' - (-9.8)| with G' the shown
  // flight's constant, as Table 2 gives it ("constant", default: the flight falls under exactly
  // the constant asked for), or the change from each source's own measured centre-of-mass
  // gravity, G' = g_source +- level ("from-source": the error is the same size on every source).
  bool gravity_from_source = false;
  std::vector<Condition> conditions;
  // `compare = [["A", "B"], ...]`: pairs of condition ids the report compares, beside every pair
  // that differs only in render mode (compared anyway).
  std::vector<std::pair<std::string, std::string>> comparisons;
  staircase::Order order = staircase::Order::Random;
  int training_trials = 0;
  double training_error_fraction = 0.5;
  bool training_feedback = false;  // tell the participant after each practice trial whether they were right
  int block_trials = 40;        // trials between running fits (and breaks)
  bool breaks = true;
  bool repeat_dropped = true;   // put back trials with late frames ...
  int max_put_backs = 2;        // ... at most this many times each; then they count, flagged by dropped_frames
  int max_trials = 2000;        // safety net for a session
  // display
  int width = 1280, height = 720;
  bool fullscreen = false;
  int monitor = 0;
  double content_rate = 30.0;
  TimingPolicy timing_check = TimingPolicy::Warn;  // "warn", "refuse" or "off"
  double sphere_radius = 0.12;
  int blur_samples = 2;         // slices of the 1/40 s exposure sharing the samples: 1 (no blur), 2 or 4
  int msaa = 4;                 // anti-aliasing samples per pixel: 0 (none), 1, 2, 4, 8 or 16
  int shadow_size = 256;        // shadow map texels across the figure's light box
  // [instructions]: texts that replace the participant screens' defaults, one list of lines per
  // screen (see participant_texts.h for the names).
  std::map<std::string, std::vector<std::string>> instructions;
  // simulation
  SimulatedObserver observer;      // "paper" (default), "metric" or an observer spec (see staircase-sim)
  double observer_spread = 0.15;   // between participants (paper observer)
  double criterion = 0.5;          // yes/no criterion of simulated observers ...
  double criterion_spread = 0.0;   // ... each participant's drawn around it with this standard deviation
  double sphere_threshold_scale = 1.0;  // the paper observer's thresholds in sphere conditions, times the human's
  double metric_noise = 0.3;       // metric observer's internal noise
  // The participant's page may answer by itself (/s/STUDY?participant=ID&observer=SPEC&seed=S),
  // its sessions marked as simulated in their manifests: for testing a study online.
  bool simulate_in_browser = false;
  // analysis: [analysis] target_probability (2AFC only) or target_dprime, at most one set;
  // `target` is where every threshold is read, as load_config resolves it (ThresholdTarget).
  std::optional<double> target_probability, target_dprime;
  ThresholdTarget target;
  int running_fit_bootstrap = 200;
  // check-design: what each condition's group threshold must achieve over simulated studies, in
  // Table 2's units (m/s, m/s^2); an unset one is not checked.
  struct Tolerances {
    double max_bias = INFINITY;  // |mean - planted|
    double max_sd = INFINITY;    // between studies
    double min_coverage = 0;     // share of 95 % intervals holding the planted threshold
  } check;
};

// Condition k's simulated observer: its own, or the study's.
inline const SimulatedObserver& observer_of(const StudyConfig& c, const Condition& k) { return k.observer ? *k.observer : c.observer; }

// The factor on condition k's planted thresholds in simulation: its threshold_scale, times
// sphere_threshold_scale when it is drawn as a sphere.
inline double planted_scale(const StudyConfig& c, const Condition& k) {
  return k.threshold_scale * (k.render == Render::Sphere ? c.sphere_threshold_scale : 1.0);
}

// The fewest trials a session of `config` can take: its training, every fixed level's repeats,
// and each controller's least (its trial count; one trial per reversal it must see; none for
// QUEST+ with stop_sd). Catch trials and put-backs come on top. [study] max_trials must allow it.
int fewest_trials(const StudyConfig& config);

// The largest study config read: 1 MiB (a config is a page or two of TOML).
constexpr std::size_t kMaxConfigBytes = std::size_t{1} << 20;

// Reads and validates; throws ConfigError (also for a file that is not a regular one, or larger
// than kMaxConfigBytes).
StudyConfig load_config(const std::filesystem::path& path);
StudyConfig parse_config(const std::string& text, const std::filesystem::path& path);

}  // namespace ballistic::experiment
