// render and play: a motion on screen or in a PNG, as a character or a sphere.
#include <cstdio>
#include <memory>
#include <string>

#include "ballistic/display/offscreen.h"
#include "ballistic/display/presenter.h"
#include "ballistic/experiment/commands.h"
#include "ballistic/stimulus/bvh.h"

namespace ballistic::experiment {

void add_display_commands(CLI::App& app) {
  {
    auto* cmd = app.add_subcommand("render", "Render a motion to a PNG (headless: under xvfb-run -a)");
    struct Args { std::string file, out; bool sphere = false; int frame = -1, sheet = 0, width = 1280, height = 720; };
    auto a = std::make_shared<Args>();
    cmd->add_option("FILE", a->file, "BVH file")->required();
    cmd->add_option("--out", a->out, "PNG to write")->required();
    cmd->add_flag("--sphere", a->sphere, "A sphere on the centre-of-mass path instead of the character");
    auto* f = cmd->add_option("--frame", a->frame, "Frame to render (default: the middle of the motion)");
    cmd->add_option("--contact-sheet", a->sheet, "N evenly spaced frames in one image")->excludes(f);
    cmd->add_option("--width", a->width, "Pixels")->capture_default_str();
    cmd->add_option("--height", a->height, "Pixels")->capture_default_str();
    cmd->callback([a] {
      if (a->width < 16 || a->height < 16 || a->width > 8192 || a->height > 8192)
        throw CommandError("--width and --height must be between 16 and 8192 pixels");
      if (a->out.size() < 4 || a->out.substr(a->out.size() - 4) != ".png") throw CommandError(a->out + ": the output must be a .png file");
      const stimulus::Motion m = stimulus::read_bvh(a->file);
      const display::Track track = display::make_track(m);
      display::SceneOptions o;
      o.mode = a->sphere ? display::Mode::Sphere : display::Mode::Human;
      display::Offscreen offscreen;
      display::Image img;
      if (a->sheet > 0) {
        img = offscreen.contact_sheet(track, a->sheet, a->width, a->height, o);
      } else {
        const int frame = a->frame < 0 ? m.frames / 2 : a->frame;
        if (frame >= m.frames) throw CommandError("--frame " + std::to_string(frame) + " is past the last frame (" + std::to_string(m.frames - 1) + ")");
        img = offscreen.render(track, frame * m.frame_time, a->width, a->height, o);
      }
      display::write_png(img, a->out);
      std::printf("wrote %s (%dx%d)\n", a->out.c_str(), img.width, img.height);
    });
  }
  {
    auto* cmd = app.add_subcommand("play", "Show a motion in a window at 30 Hz");
    struct Args { std::string file; bool sphere = false, loop = false; };
    auto a = std::make_shared<Args>();
    cmd->add_option("FILE", a->file, "BVH file")->required();
    cmd->add_flag("--sphere", a->sphere, "A sphere on the centre-of-mass path instead of the character");
    cmd->add_flag("--loop", a->loop, "Repeat until the window is closed");
    cmd->callback([a] {
      const stimulus::Motion m = stimulus::read_bvh(a->file);
      const display::Track track = display::make_track(m);
      display::Window window;
      display::SceneOptions o;
      o.mode = a->sphere ? display::Mode::Sphere : display::Mode::Human;
      display::Renderer renderer(window.width(), window.height(), o);
      do {
        const display::PresentationReport r = display::present(window, renderer, track);
        std::printf("%d frames in %.3f s, %d late\n", r.content_frames, r.duration, r.late_frames);
      } while (a->loop && !window.should_close());
    });
  }
}

}  // namespace ballistic::experiment
