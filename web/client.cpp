// The participant's client in a browser: each trial the study server hands out is made into
// motion by the same appendix routines as in the lab, and drawn by the same renderer (WebGL 2)
// at the display's refresh, on the browser's animation frames, every refresh timed. The page's
// script (client.html) talks to the server and calls these functions (ccall):
//
//   ballistic_open(study_json)   the study's display settings (GET /api/v1/study's "display"):
//                                opens the canvas and its renderers
//   ballistic_measure(frames)    times `frames` animation frames; Module.onMeasured(json) gets
//                                the refresh rate and the study's timing check of it
//   ballistic_prepare(trial_json)  makes a trial (POST sessions' or PUT trials' "next") and draws
//                                it off screen once, so that the GL has done its first draws
//                                before the stimulus (the page calls it as the fixation shows)
//   ballistic_show()             presents the prepared trial from the next animation frame;
//                                Module.onShown(json) gets its timing
//   ballistic_still(trial_json, t)  draws the trial's motion with the error at time t (s), held
//   ballistic_observe(spec, seed, participant, trial_json)  a simulated participant's answer:
//                                the JSON {"positive", "response", "rating"} at ballistic_answer()
//
// Each returns 0, or 1 with ballistic_error() saying why in one line.
#include <emscripten.h>
#include <emscripten/html5.h>

#include <algorithm>
#include <charconv>
#include <cstring>
#include <cmath>
#include <cstdio>
#include <exception>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "ballistic/core/hash.h"
#include "ballistic/core/numbers.h"
#include "ballistic/core/random.h"
#include "ballistic/display/pacing.h"
#include "ballistic/display/renderer.h"
#include "ballistic/display/scene.h"
#include "ballistic/display/window.h"
#include "ballistic/staircase/observer.h"
#include "ballistic/stimulus/error.h"
#include "ballistic/stimulus/perturb.h"
#include "ballistic/stimulus/source_jump.h"
#include "ballistic/stimulus/synthetic.h"

namespace {

using namespace ballistic;
using nlohmann::json;

// The study's [display] settings, as the server gives them.
struct DisplaySettings {
  int width = 1280, height = 720;
  double content_rate = 30.0, sphere_radius = 0.12;
  int blur_samples = 2, msaa = 4, shadow_size = 256;
  std::string timing_check = "warn";
};

DisplaySettings display_settings(const json& study) {
  const json& d = study.at("display");
  DisplaySettings s;
  s.width = d.at("width").get<int>();
  s.height = d.at("height").get<int>();
  s.content_rate = d.at("content_rate").get<double>();
  s.sphere_radius = d.at("sphere_radius").get<double>();
  s.blur_samples = d.at("blur_samples").get<int>();
  s.msaa = d.at("msaa").get<int>();
  s.shadow_size = d.at("shadow_size").get<int>();
  s.timing_check = d.at("timing_check").get<std::string>();
  return s;
}

// A trial's error, as the server's trial JSON gives it.
stimulus::ErrorSpec error_spec(const json& e) {
  stimulus::ErrorSpec s;
  s.variety = stimulus::parse_variety(e.at("variety").get<std::string>());
  s.horizontal = e.at("horizontal").get<double>();
  s.vertical = e.at("vertical").get<double>();
  s.gravity = e.at("gravity").get<double>();
  s.deseam = stimulus::parse_deseam(e.at("deseam").get<std::string>());
  return s;
}

// What is on the canvas over the animation frames.
enum class Phase { Idle, Measuring, First, Gap, Second };

struct Client {
  DisplaySettings settings;
  std::unique_ptr<display::Window> window;
  std::unique_ptr<display::Renderer> human, sphere;
  std::map<std::string, stimulus::SourceJump> sources;  // prepared once each
  stimulus::Motion modified;
  stimulus::StimulusWorkspace workspace;
  display::Track first, second;  // the intervals' tracks (yes/no: first only)
  display::Renderer* renderer = nullptr;
  std::optional<display::RefreshPacer> pacer;
  display::FrameTiming shown;  // the trial's refreshes so far (2AFC: both intervals)
  Phase phase = Phase::Idle;
  double gap_until = 0;        // s: the fixation between the intervals ends
  double first_refresh = -1, last_refresh = 0;  // s on the animation frames' clock: the stimulus' first and last
  double interval_first = -1;                   // s on that clock: the current interval's first refresh
  double refresh_rate = 60.0;  // Hz, measured
  std::vector<double> measured;
  int to_measure = 0;
  bool prepared = false;       // ballistic_prepare made a trial that ballistic_show has not shown
  std::string task = "yesno";  // the study's
  bool ratings = false;
  std::string answer;  // the last simulated answer, JSON
  std::string error;
};

Client& client() {
  static Client c;
  return c;
}

// builtin:jumpNN, prepared as the server's sources are.
const stimulus::SourceJump& source(Client& c, const std::string& name) {
  const auto at = c.sources.find(name);
  if (at != c.sources.end()) return at->second;
  int index = 0;
  if (std::sscanf(name.c_str(), "builtin:jump%d", &index) != 1)
    throw std::runtime_error("source " + name + " is a file; this client makes the built-in jumps only");
  return c.sources.emplace(name, stimulus::prepare_source(stimulus::builtin_jump(index))).first->second;
}

// The trial's motions made, and the renderer of its mode picked.
void prepare(Client& c, const json& trial) {
  if (!c.window) throw std::runtime_error("the study is not open (ballistic_open first)");
  stimulus::apply_error(source(c, trial.at("source").get<std::string>()), error_spec(trial.at("error")), c.modified, c.workspace);
  const stimulus::SphereOptions sphere{c.settings.sphere_radius};
  const int with_error = trial.at("interval_with_error").get<int>();
  const display::Track modified = display::make_track(c.modified, sphere);
  c.second = {};
  if (with_error == 0) {
    c.first = modified;
  } else {
    const display::Track unchanged = display::make_track(source(c, trial.at("other_source").get<std::string>()).motion, sphere);
    c.first = with_error == 1 ? modified : unchanged;
    c.second = with_error == 1 ? unchanged : modified;
  }
  c.phase = Phase::Idle;
  c.renderer = trial.at("render").get<std::string>() == "sphere" ? c.sphere.get() : c.human.get();
}

// Calls the page's handler Module[name] with a JSON text.
EM_JS(void, call_page, (const char* name, const char* text), {
  const f = Module[UTF8ToString(name)];
  if (f) f(JSON.parse(UTF8ToString(text)));
});

json timing_json(const display::FrameTiming& t) {
  return json{{"refreshes", t.refresh_times.size()},  {"refresh_times", t.refresh_times}, {"mean_interval", t.mean_interval},
              {"sd_interval", t.sd_interval}, {"longer_than_1_5", t.longer_than_1_5}, {"longer_than_1_2", t.longer_than_1_2},
              {"late_frames", t.late_frames}, {"refresh_rate", t.refresh_rate}};
}

// Adds one interval's refreshes, the first `offset` s after the trial's first, to the trial's.
void add_interval(display::FrameTiming& trial, const display::FrameTiming& interval, double offset) {
  const std::size_t before = trial.refresh_times.size(), after = interval.refresh_times.size();
  for (double t : interval.refresh_times) trial.refresh_times.push_back(offset + t);
  const double n0 = before > 1 ? before - 1.0 : 0.0, n1 = after > 1 ? after - 1.0 : 0.0;
  if (n0 + n1 > 0) {
    const double mean = (n0 * trial.mean_interval + n1 * interval.mean_interval) / (n0 + n1);
    const double ss = (n0 > 1 ? (n0 - 1) * trial.sd_interval * trial.sd_interval : 0) + n0 * std::pow(trial.mean_interval - mean, 2) +
                      (n1 > 1 ? (n1 - 1) * interval.sd_interval * interval.sd_interval : 0) + n1 * std::pow(interval.mean_interval - mean, 2);
    trial.mean_interval = mean;
    trial.sd_interval = n0 + n1 > 1 ? std::sqrt(ss / (n0 + n1 - 1)) : 0;
  }
  trial.longer_than_1_5 += interval.longer_than_1_5;
  trial.longer_than_1_2 += interval.longer_than_1_2;
  trial.late_frames += interval.late_frames;
  trial.refresh_rate = interval.refresh_rate;
}

void start_interval(Client& c, const display::Track& track) {
  const int frames = static_cast<int>(std::floor(track.duration() * c.settings.content_rate + 1e-9)) + 1;
  c.pacer.emplace(frames, c.settings.content_rate, c.refresh_rate);
}

// One animation frame (t: its timestamp, ms): the measurement or the stimulus goes on.
EM_BOOL on_frame(double t_ms, void*) {
  Client& c = client();
  const double t = t_ms / 1e3;
  if (c.phase == Phase::Measuring) {
    c.measured.push_back(t);
    if (static_cast<int>(c.measured.size()) < c.to_measure) return EM_TRUE;
    c.refresh_rate = display::measured_refresh_rate(c.measured);
    const std::string problem = display::rate_problem(c.settings.content_rate, c.refresh_rate);
    c.phase = Phase::Idle;
    call_page("onMeasured", json{{"refresh_rate", c.refresh_rate}, {"problem", problem}, {"timing_check", c.settings.timing_check}}.dump().c_str());
    return EM_FALSE;
  }
  if (c.phase == Phase::Gap) {
    if (t < c.gap_until) return EM_TRUE;
    c.phase = Phase::Second;
    start_interval(c, c.second);
    call_page("onSecondInterval", "{}");
  }
  const display::Track& track = c.phase == Phase::Second ? c.second : c.first;
  if (c.first_refresh < 0) c.first_refresh = t;
  if (c.interval_first < 0) c.interval_first = t;
  const int frame = c.pacer->at_refresh(t);
  if (frame >= 0) {
    c.renderer->draw(track, frame / c.settings.content_rate);
    c.renderer->blit_to_screen(c.window->width(), c.window->height());
    return EM_TRUE;
  }
  if (!c.pacer->done()) return EM_TRUE;
  add_interval(c.shown, c.pacer->timing(), c.interval_first - c.first_refresh);
  c.interval_first = -1;
  if (c.phase == Phase::First && !c.second.positions.empty()) {
    c.phase = Phase::Gap;  // between the intervals, 0.5 s of the fixation screen, as in the lab
    c.gap_until = t + 0.5;
    c.window->fill(0.5f);
    call_page("onGap", "{}");
    return EM_TRUE;
  }
  c.phase = Phase::Idle;
  c.last_refresh = t;
  json shown = timing_json(c.shown);
  shown["first_refresh"] = c.first_refresh;
  shown["last_refresh"] = c.last_refresh;
  call_page("onShown", shown.dump().c_str());
  return EM_FALSE;
}

// Runs `work`; 0, or 1 with the error kept for ballistic_error().
template <class Work>
int attempt(Work&& work) {
  try {
    client().error.clear();
    work(client());
    return 0;
  } catch (const std::exception& e) {
    client().error = e.what();
    return 1;
  }
}

}  // namespace

extern "C" {

EMSCRIPTEN_KEEPALIVE const char* ballistic_error() { return client().error.c_str(); }

EMSCRIPTEN_KEEPALIVE int ballistic_open(const char* study_json) {
  return attempt([&](Client& c) {
    const json study = json::parse(study_json);
    c.settings = display_settings(study);
    c.task = study.at("task").get<std::string>();
    c.ratings = study.at("ratings").get<bool>();
    display::WindowOptions wo;
    wo.width = c.settings.width;
    wo.height = c.settings.height;
    c.window = std::make_unique<display::Window>(wo);
    display::SceneOptions o;
    o.blur_samples = c.settings.blur_samples;
    o.msaa = c.settings.msaa;
    o.shadow_size = c.settings.shadow_size;
    c.human = std::make_unique<display::Renderer>(c.window->width(), c.window->height(), o);
    o.mode = display::Mode::Sphere;
    c.sphere = std::make_unique<display::Renderer>(c.window->width(), c.window->height(), o);
  });
}

EMSCRIPTEN_KEEPALIVE int ballistic_measure(int frames) {
  return attempt([&](Client& c) {
    if (!c.window) throw std::runtime_error("the study is not open (ballistic_open first)");
    c.measured.clear();
    c.to_measure = std::max(frames, 2);
    c.phase = Phase::Measuring;
    emscripten_request_animation_frame_loop(on_frame, nullptr);
  });
}

EMSCRIPTEN_KEEPALIVE int ballistic_prepare(const char* trial_json) {
  return attempt([&](Client& c) {
    prepare(c, json::parse(trial_json));
    // The browser runs a frame's GL work after the script returns, and a first draw compiles
    // shader variants (0.4 s on SwiftShader): done during the fixation, not the stimulus' first
    // frames, which otherwise came late in most trials.
    c.renderer->draw(c.first, 0.0);
    c.renderer->draw(c.first, c.first.duration());
    c.prepared = true;
  });
}

EMSCRIPTEN_KEEPALIVE int ballistic_show() {
  return attempt([&](Client& c) {
    if (!c.prepared) throw std::runtime_error("no trial is prepared (ballistic_prepare first)");
    c.prepared = false;
    c.shown = {};
    c.first_refresh = c.interval_first = -1;
    c.phase = Phase::First;
    start_interval(c, c.first);
    emscripten_request_animation_frame_loop(on_frame, nullptr);
  });
}

EMSCRIPTEN_KEEPALIVE int ballistic_still(const char* trial_json, double t) {
  return attempt([&](Client& c) {
    const json trial = json::parse(trial_json);
    prepare(c, trial);
    // The interval with the error, whose track prepare() made.
    const display::Track& track = trial.at("interval_with_error").get<int>() == 2 ? c.second : c.first;
    c.renderer->draw(track, std::clamp(t, 0.0, track.duration()));
    c.renderer->blit_to_screen(c.window->width(), c.window->height());
  });
}

EMSCRIPTEN_KEEPALIVE const char* ballistic_answer() { return client().answer.c_str(); }

// As simulate's observer of this spec answers: its response at the trial's level (0 for a catch
// trial), drawn from core::answer_rng of the study's seed, the participant's stream and the
// trial's index.
EMSCRIPTEN_KEEPALIVE int ballistic_observe(const char* spec, const char* seed, const char* participant, const char* trial_json) {
  return attempt([&](Client& c) {
    const staircase::Observer observer = staircase::parse_observer(spec);
    std::uint64_t s = 0;
    const char* end = seed + std::strlen(seed);
    if (std::from_chars(seed, end, s).ptr != end || seed == end) throw std::invalid_argument(std::string("seed '") + seed + "' is not a whole number");
    const json trial = json::parse(trial_json);
    std::mt19937_64 rng = core::answer_rng(s, core::fnv1a64(participant), trial.at("index").get<int>());
    const bool catch_trial = trial.at("kind").get<std::string>() == "catch";
    const staircase::Response r = observer.respond(catch_trial ? 0.0 : trial.at("level").get<double>(), rng);
    const int with_error = trial.at("interval_with_error").get<int>();
    const std::string response = c.task == "2afc" ? std::to_string(r.positive ? with_error : 3 - with_error) : r.positive ? "error" : "no error";
    c.answer = json{{"positive", r.positive}, {"response", response}, {"rating", c.ratings ? std::max(0, r.rating) : -1}}.dump();
  });
}

}  // extern "C"
