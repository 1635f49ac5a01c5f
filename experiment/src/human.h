// The responder for real participants (in the drawing library): the display shows each stimulus
// and takes the keys.
#pragma once

#include <memory>

#include "ballistic/display/scene.h"
#include "ballistic/experiment/session.h"

namespace ballistic::experiment {

// How the study's [display] draws a jump in `mode`: blur, anti-aliasing, shadows (the sphere's
// size goes with its track: make_track(motion, {config.sphere_radius})).
display::SceneOptions scene_options(const StudyConfig& config, display::Mode mode = display::Mode::Human);

// Opens the study's window and shows the instructions, waiting for a key; then each respond()
// shows fixation, the jump (or the two intervals), and the prompt: E / N (and 0-9 with ratings)
// or 1 / 2. Escape pauses and asks: Q quits, any other key repeats the trial. Throws
// display::DisplayError when there is no display.
std::unique_ptr<Responder> make_human_responder(const StudyConfig& config);

}  // namespace ballistic::experiment
