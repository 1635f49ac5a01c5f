// The responder for real participants (in the drawing library): the display shows each stimulus
// and takes the keys.
#pragma once

#include <memory>

#include "ballistic/display/scene.h"
#include "ballistic/experiment/participant_texts.h"
#include "ballistic/experiment/session.h"

namespace ballistic::experiment {

// How the study's [display] draws a jump in `mode`: blur, anti-aliasing, shadows (the sphere's
// size goes with its track: make_track(motion, {config.sphere_radius})).
display::SceneOptions scene_options(const StudyConfig& config, display::Mode mode = display::Mode::Human);

// Opens the study's window. on_start() shows the welcome and waits for a key; each respond()
// then shows fixation, the jump (or the two intervals) and the prompts of the study's response
// scheme (top-row and number-pad digits alike), announcing practice and its end, with feedback
// after practice trials when the study asks. Keys during the stimulus are kept as anticipations.
// At any prompt Q asks "quit?" (Y quits); Escape pauses at once at a prompt, or at the end of the
// stimulus during one; after a pause an unanswered trial's stimulus is shown again (counted in
// reshown), an answered one's never. A window closed or destroyed by the window system quits.
// Throws display::DisplayError when there is no display.
std::unique_ptr<Responder> make_human_responder(const StudyConfig& config, const ParticipantTexts& texts);

}  // namespace ballistic::experiment
