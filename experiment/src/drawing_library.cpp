// libballistic_drawing.so: everything the program draws with, loaded by drawing() on first use.
// Its one exported symbol is the table of entry points.
#include <cstdio>
#include <string>

#include "ballistic/analysis/plot_png.h"
#include "ballistic/display/offscreen.h"
#include "ballistic/display/presenter.h"
#include "ballistic/display/window.h"
#include "ballistic/experiment/commands.h"
#include "drawing.h"
#include "human.h"

namespace ballistic::experiment {
namespace {

void render(const stimulus::Motion& m, const RenderRequest& r) {
  const display::Track track = display::make_track(m);
  display::SceneOptions o;
  o.mode = r.sphere ? display::Mode::Sphere : display::Mode::Human;
  display::Offscreen offscreen;
  display::Image img;
  if (r.sheet > 0) {
    img = offscreen.contact_sheet(track, r.sheet, r.width, r.height, o);
  } else {
    const int frame = r.frame < 0 ? m.frames / 2 : r.frame;
    if (frame >= m.frames) throw CommandError("--frame " + std::to_string(frame) + " is past the last frame (" + std::to_string(m.frames - 1) + ")");
    img = offscreen.render(track, frame * m.frame_time, r.width, r.height, o);
  }
  display::write_png(img, r.out);
  std::printf("wrote %s (%dx%d)\n", r.out.c_str(), img.width, img.height);
}

void play(const stimulus::Motion& m, bool sphere, bool loop) {
  const display::Track track = display::make_track(m);
  display::Window window;
  display::SceneOptions o;
  o.mode = sphere ? display::Mode::Sphere : display::Mode::Human;
  display::Renderer renderer(window.width(), window.height(), o);
  do {
    const display::PresentationReport r = display::present(window, renderer, track);
    std::printf("%d frames in %.3f s, %d late\n", r.content_frames, r.duration, r.late_frames);
  } while (loop && !window.should_close());
}

const Drawing kDrawing{kDrawingAbi, analysis::write_png, render, play, make_human_responder};

}  // namespace
}  // namespace ballistic::experiment

extern "C" __attribute__((visibility("default"))) const ballistic::experiment::Drawing* ballistic_drawing() {
  return &ballistic::experiment::kDrawing;
}
