// Simulated observers: the response a participant would give to a stimulus at some level.
//
// Levels are in the paper's units (m/s for velocity errors, m/s^2 for gravity-error magnitude);
// observers draw from the caller's generator and hold no other state, so a seeded session is
// reproducible.
#pragma once

#include <random>
#include <string>
#include <string_view>
#include <vector>

#include "ballistic/core/paper.h"
#include "ballistic/core/psychometric.h"

namespace ballistic::staircase {

// psi(x) = gamma + (1 - gamma - lambda) F(x; alpha, beta): core::psychometric, with F one of
// the sigmoid families of core::Family (cumnorm, logistic, weibull, gumbel).
struct PsychometricFunction {
  core::Family family = core::Family::CumulativeNormal;
  double alpha = 0.0, beta = 1.0, gamma = 0.0, lambda = 0.0;
  double operator()(double x) const;
  double core(double x) const;  // F alone
};

// Signal detection: d'(E) = max(0, intercept + (|E| / alpha)^beta). Two-interval forced
// choice: P(correct) = Phi(d' / sqrt 2). Yes/no with criterion c: hit rate Phi(d' - c), false
// alarm rate Phi(-c). A lapse (rate `lapse`) answers at random instead (core::sdt_probability).
struct SignalDetection {
  core::Task task = core::Task::TwoInterval;
  double alpha = 1.0, beta = 1.0, intercept = 0.0;
  double criterion = 0.0;
  double lapse = 0.0;
  std::vector<double> rating_criteria;  // ascending, 9 for 0-9 ratings; empty: no ratings
  double dprime(double level) const;
  double positive_probability(double level) const;  // P(correct) or hit rate
  double false_alarm_rate() const;                  // yes/no, level 0 (catch trial)
};

struct Response {
  bool positive;   // correct (2AFC) or "error seen" (yes/no)
  int rating = -1; // 0 (sure there is an error) .. 9 (sure there is none); -1 without ratings
};

// An observer: either model, behind one interface that the staircases and the experiment use.
class Observer {
 public:
  explicit Observer(PsychometricFunction f) : kind_(Kind::Psychometric), psi_(f) {}
  explicit Observer(SignalDetection s) : kind_(Kind::SignalDetection), sdt_(std::move(s)) {}

  // P(positive response) at `level`.
  double probability(double level) const;
  // One response to a stimulus at `level` (for yes/no, level 0 is a catch trial).
  Response respond(double level, std::mt19937_64& rng) const;
  // The level where probability(level) = p, by bisection in [lo, hi] (for a signal-detection
  // observer, whose d' is of |E|, in [max(lo, 0), hi]); throws std::domain_error if not bracketed.
  double level_for(double p, double lo, double hi) const;

 private:
  enum class Kind { Psychometric, SignalDetection } kind_;
  PsychometricFunction psi_;
  SignalDetection sdt_;
};

// Parses an observer spec such as "cumnorm:alpha=0.5,beta=0.2,gamma=0.5,lambda=0.02",
// "weibull:alpha=0.3,beta=3,gamma=0.5", "sdt2afc:alpha=0.1,beta=1" or
// "sdtyn:alpha=0.1,beta=1,c=1,lapse=0.02". Throws std::invalid_argument naming the bad part.
Observer parse_observer(std::string_view spec);

// A yes/no signal-detection observer on the condition's Table 1 line (alpha = 1 / slope,
// beta = 1, the line's intercept), so d' = 0.25 falls at the paper's Table 2 threshold. `spread`
// scales the slope of participant `participant_z` (a standard normal draw) by exp(spread * z).
SignalDetection paper_observer(core::PaperCondition c, core::Task task = core::Task::YesNo, double spread = 0.0,
                               double participant_z = 0.0);

}  // namespace ballistic::staircase
