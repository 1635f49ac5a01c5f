// The responder for real participants: the display shows each stimulus and takes the keys.
#pragma once

#include <memory>

#include "ballistic/display/window.h"
#include "ballistic/experiment/session.h"

namespace ballistic::experiment {

// Shows the instructions and waits for a key; then each respond() shows fixation, the jump (or
// the two intervals), and the prompt: E / N (and 0-9 with ratings) or 1 / 2. Escape pauses and
// asks: Q quits, any other key repeats the trial.
std::unique_ptr<Responder> make_human_responder(const StudyConfig& config, display::Window& window);

}  // namespace ballistic::experiment
