// A person at the display: fixation, the jump (or two), the prompt, the keys.
#include <GLFW/glfw3.h>

#include <chrono>
#include <memory>
#include <thread>

#include "ballistic/display/presenter.h"
#include "ballistic/display/screens.h"
#include "ballistic/display/window.h"
#include "human.h"

namespace ballistic::experiment {
namespace {

using namespace ballistic::display;

void pause_for(double seconds) { std::this_thread::sleep_for(std::chrono::duration<double>(seconds)); }

WindowOptions window_options(const StudyConfig& c) {
  WindowOptions wo;
  wo.width = c.width;
  wo.height = c.height;
  wo.fullscreen = c.fullscreen;
  wo.monitor = c.monitor;
  wo.title = "ballistic: " + c.name;
  return wo;
}

class HumanResponder : public Responder {
 public:
  explicit HumanResponder(const StudyConfig& c)
      : c_(c), window_(window_options(c)), keyboard_(window_), fixation_(window_, fixation_screen(), 64),
        prompt_(window_, c.task == core::Task::TwoInterval ? two_interval_prompt() : yes_no_prompt()),
        rating_(window_, rating_prompt()),
        pause_(window_, pause_prompt()) {
    human_ = std::make_unique<Renderer>(window_.width(), window_.height(), scene_options(c, Mode::Human));
    sphere_ = std::make_unique<Renderer>(window_.width(), window_.height(), scene_options(c, Mode::Sphere));
    TextScreen intro(window_, instructions_screen(c.task == core::Task::TwoInterval));
    intro.show();
    keyboard_.clear();
    keyboard_.wait({});
  }

  bool simulated() const override { return false; }
  std::string display() const override {
    return std::to_string(window_.width()) + "x" + std::to_string(window_.height()) + " @ " +
           std::to_string(static_cast<int>(window_.refresh_rate())) + " Hz";
  }

  Answer respond(const Stimulus& s, std::mt19937_64& rng) override {
    Renderer& r = s.render == Render::Sphere ? *sphere_ : *human_;
    PresentOptions po;
    po.content_rate = c_.content_rate;
    Answer a;
    fixation_.show();
    pause_for(0.5);
    if (c_.task == core::Task::TwoInterval) {
      const Track first = make_track(s.interval_with_error == 1 ? *s.modified : *s.unchanged, {c_.sphere_radius});
      const Track second = make_track(s.interval_with_error == 2 ? *s.modified : *s.unchanged, {c_.sphere_radius});
      a.dropped_frames += present(window_, r, first, po).late_frames;
      fixation_.show();
      pause_for(0.5);
      a.dropped_frames += present(window_, r, second, po).late_frames;
    } else {
      a.dropped_frames += present(window_, r, make_track(*s.modified, {c_.sphere_radius}), po).late_frames;
    }
    const double offset = display_time();
    prompt_.show();
    keyboard_.clear();
    const std::vector<int> keys = c_.task == core::Task::TwoInterval ? std::vector<int>{GLFW_KEY_1, GLFW_KEY_2}
                                                               : std::vector<int>{GLFW_KEY_E, GLFW_KEY_N};
    const auto key = keyboard_.wait(keys);
    if (!key || key->key == GLFW_KEY_ESCAPE) return paused(s, rng);
    a.reaction_time = key->time - offset;
    if (c_.task == core::Task::TwoInterval) {
      const int chosen = key->key == GLFW_KEY_1 ? 1 : 2;
      a.response = std::to_string(chosen);
      a.positive = chosen == s.interval_with_error;
    } else {
      a.positive = key->key == GLFW_KEY_E;
      a.response = a.positive ? "error" : "no error";
      if (c_.rating) {
        rating_.show();
        std::vector<int> digits;
        for (int d = 0; d <= 9; ++d) digits.push_back(GLFW_KEY_0 + d);
        const auto r2 = keyboard_.wait(digits);
        if (!r2 || r2->key == GLFW_KEY_ESCAPE) return paused(s, rng);
        a.rating = r2->key - GLFW_KEY_0;
      }
    }
    return a;
  }

  void on_break(int block) override {
    TextScreen b(window_, break_screen(block));
    b.show();
    keyboard_.clear();
    const auto k = keyboard_.wait({});
    (void)k;
  }

  void on_end() override {
    TextScreen e(window_, end_screen());
    e.show();
    pause_for(1.0);
  }

 private:
  // Escape: ask before quitting; anything else runs the same trial again.
  Answer paused(const Stimulus& s, std::mt19937_64& rng) {
    pause_.show();
    keyboard_.clear();
    const auto k = keyboard_.wait({});
    if (!k || k->key == GLFW_KEY_Q || k->key == GLFW_KEY_ESCAPE) {  // Escape twice quits too
      Answer q;
      q.quit = true;
      return q;
    }
    return respond(s, rng);
  }

  const StudyConfig& c_;
  Window window_;
  Keyboard keyboard_;
  TextScreen fixation_, prompt_, rating_, pause_;
  std::unique_ptr<Renderer> human_, sphere_;
};

}  // namespace

SceneOptions scene_options(const StudyConfig& c, Mode mode) {
  SceneOptions o;
  o.mode = mode;
  o.blur_samples = c.blur_samples;
  o.msaa = c.msaa;
  o.shadow_size = c.shadow_size;
  return o;
}

std::unique_ptr<Responder> make_human_responder(const StudyConfig& c) { return std::make_unique<HumanResponder>(c); }

}  // namespace ballistic::experiment
