// The commands' drawing, loaded on first use. OpenImageIO, GLFW and OpenGL, with the 270-odd
// shared libraries they bring, live in libballistic_drawing.so beside the program (or in
// ../lib/ballistic/ from it, installed), so that the commands that draw nothing start at once.
// The library is built from the same sources as the program, so the two share these types.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "ballistic/analysis/plot.h"
#include "ballistic/experiment/config.h"
#include "ballistic/experiment/participant_texts.h"
#include "ballistic/experiment/session.h"
#include "ballistic/stimulus/motion.h"

namespace ballistic::experiment {

// render: one frame (default the middle one) or a contact sheet of N frames, as a PNG.
struct RenderRequest {
  std::string out;
  bool sphere = false;
  int frame = -1, sheet = 0, width = 1280, height = 720;
};

// What the drawing library offers: one table of entry points, `ballistic_drawing()` in it.
struct Drawing {
  int abi = 0;  // kDrawingAbi of the build that made it; a library of another build is refused
  // analysis::write_png: the panels in `columns` columns, written atomically as a PNG.
  void (*write_plot)(const std::vector<analysis::Panel>& panels, const std::filesystem::path& path, int width,
                     int panel_height, int columns) = nullptr;
  // The render command's work: writes the PNG and says so on stdout.
  void (*render)(const stimulus::Motion& motion, const RenderRequest& request) = nullptr;
  // The play command's work: the motion in a window at 30 Hz, once or until the window closes.
  void (*play)(const stimulus::Motion& motion, bool sphere, bool loop) = nullptr;
  // A person at the display (make_human_responder in human.h): opens the study's window and
  // shows `texts`.
  std::unique_ptr<Responder> (*human_responder)(const StudyConfig& config, const ParticipantTexts& texts) = nullptr;
  // The screens a participant of the study meets in `run`, one PNG each into the folder `out`
  // (which exists), in the order met: the welcome, practice and its end (when the study has
  // practice), fixation, `jump` at `time` s as the study shows it (blur, anti-aliasing, shadows;
  // and as a sphere if a condition uses one), the answer prompt of the study's scheme, the
  // confidence prompts (yesno+confidence), practice feedback (when asked for), a break, the
  // pause, the quit question, the end. Prints each path written.
  void (*participant_screens)(const StudyConfig& config, const ParticipantTexts& texts, const stimulus::Motion& jump,
                              double time, const std::filesystem::path& out) = nullptr;
};

inline constexpr int kDrawingAbi = 4;

// The drawing library, loaded on the first call (or by a DrawingPreload). Throws CommandError
// naming where it looked and why it could not be loaded.
const Drawing& drawing();

// Begins loading the drawing library on a thread of its own, so that a command that will draw
// (report: 0.2 s of loading) does its other work meanwhile. The destructor waits until the load
// is over, whatever its outcome: a load still running when the program exits would race the
// exit handlers (the libraries' static constructors against their destructors).
class DrawingPreload {
 public:
  DrawingPreload();
  ~DrawingPreload();
  DrawingPreload(const DrawingPreload&) = delete;
  DrawingPreload& operator=(const DrawingPreload&) = delete;
};

}  // namespace ballistic::experiment
