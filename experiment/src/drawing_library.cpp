// libballistic_drawing.so: everything the program draws with, loaded by drawing() on first use.
// Its one exported symbol is the table of entry points.
#include <algorithm>
#include <cstdio>
#include <string>

#include "ballistic/analysis/plot_png.h"
#include "ballistic/display/offscreen.h"
#include "ballistic/display/presenter.h"
#include "ballistic/display/screens.h"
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

void participant_screens(const StudyConfig& c, const ParticipantTexts& t, const stimulus::Motion& jump, double time,
                         const std::filesystem::path& out) {
  int n = 0;
  const auto write = [&](const display::Image& img, const std::string& name) {
    char prefix[16];
    std::snprintf(prefix, sizeof prefix, "%02d-", ++n);
    const std::filesystem::path path = out / (prefix + name + ".png");
    display::write_png(img, path);
    std::printf("wrote %s\n", path.string().c_str());
  };
  const auto text = [&](const std::vector<std::string>& lines, const std::string& name, int font_size = 32) {
    write(display::text_screen_image(c.width, c.height, lines, font_size), name);
  };
  text(t.welcome, "welcome");
  if (c.training_trials > 0) text(t.practice, "practice");
  text(t.fixation, "fixation", 64);
  display::SceneOptions o = scene_options(c, display::Mode::Human);
  const display::Track track = display::make_track(jump, {c.sphere_radius});
  display::Offscreen offscreen;
  write(offscreen.render(track, time, c.width, c.height, o), "jump");
  if (std::any_of(c.conditions.begin(), c.conditions.end(), [](const Condition& k) { return k.render == Render::Sphere; })) {
    o.mode = display::Mode::Sphere;
    write(offscreen.render(track, time, c.width, c.height, o), "sphere");
  }
  text(t.answer, "answer");
  if (c.response == ResponseScheme::YesNoConfidence) {
    text(t.confidence_error, "confidence-error");
    text(t.confidence_no_error, "confidence-no-error");
  }
  if (c.training_trials > 0 && c.training_feedback) {
    text(t.feedback_right, "feedback-right");
    text(fill(t.feedback_wrong, "truth", "that jump had an error"), "feedback-wrong");
  }
  if (c.training_trials > 0) text(t.test, "test");
  text(fill(t.breaks, "block", "1"), "break");
  text(t.pause, "pause");
  text(t.quit, "quit");
  text(t.end, "end");
}

const Drawing kDrawing{kDrawingAbi, analysis::write_png, render, play, make_human_responder, participant_screens};

}  // namespace
}  // namespace ballistic::experiment

extern "C" __attribute__((visibility("default"))) const ballistic::experiment::Drawing* ballistic_drawing() {
  return &ballistic::experiment::kDrawing;
}
