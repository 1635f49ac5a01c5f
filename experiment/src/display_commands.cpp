// render and play: a motion on screen or in a PNG, as a character or a sphere.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <system_error>

#include "ballistic/experiment/commands.h"
#include "cli_checks.h"
#include "ballistic/experiment/config.h"
#include "ballistic/experiment/session.h"
#include "ballistic/stimulus/bvh.h"
#include "ballistic/stimulus/perturb.h"
#include "drawing.h"

namespace ballistic::experiment {

void add_display_commands(CLI::App& app) {
  {
    auto* cmd = app.add_subcommand("render", "Render a motion to a PNG (headless: under xvfb-run -a)");
    struct Args { std::string file; RenderRequest request; };
    auto a = std::make_shared<Args>();
    RenderRequest& r = a->request;
    cmd->add_option("FILE", a->file, "BVH file")->required();
    cmd->add_option("--out", r.out, "PNG to write")->required()->check(non_empty());
    cmd->add_flag("--sphere", r.sphere, "A sphere on the centre-of-mass path instead of the character");
    auto* f = cmd->add_option("--frame", r.frame, "Frame to render (default: the middle of the motion)");
    cmd->add_option("--contact-sheet", r.sheet, "N evenly spaced frames in one image")->excludes(f);
    cmd->add_option("--width", r.width, "Pixels")->capture_default_str();
    cmd->add_option("--height", r.height, "Pixels")->capture_default_str();
    cmd->callback([a] {
      const RenderRequest& r = a->request;
      if (r.width < 16 || r.height < 16 || r.width > 8192 || r.height > 8192)
        throw CommandError("--width and --height must be between 16 and 8192 pixels");
      if (r.out.size() < 4 || r.out.substr(r.out.size() - 4) != ".png") throw CommandError(r.out + ": the output must be a .png file");
      drawing().render(stimulus::read_bvh(a->file), r);
    });
  }
  {
    auto* cmd = app.add_subcommand("play", "Show a motion in a window at 30 Hz");
    struct Args { std::string file; bool sphere = false, loop = false; };
    auto a = std::make_shared<Args>();
    cmd->add_option("FILE", a->file, "BVH file")->required();
    cmd->add_flag("--sphere", a->sphere, "A sphere on the centre-of-mass path instead of the character");
    cmd->add_flag("--loop", a->loop, "Repeat until the window is closed");
    cmd->callback([a] { drawing().play(stimulus::read_bvh(a->file), a->sphere, a->loop); });
  }
  {
    auto* cmd = app.add_subcommand("screens", "Write every screen a participant meets in run as PNGs (headless: under xvfb-run -a)");
    struct Args { std::string config, out; };
    auto a = std::make_shared<Args>();
    cmd->add_option("CONFIG", a->config, "Study config (TOML)")->required();
    cmd->add_option("--out", a->out, "Folder to write them into (created if missing)")->required()->check(non_empty());
    cmd->callback([a] {
      const StudyConfig c = load_config(a->config);
      const Sources sources = load_sources(c);
      std::error_code ec;
      std::filesystem::create_directories(a->out, ec);
      if (ec) throw CommandError(a->out + ": cannot create folder (" + ec.message() + ")");
      // The first jump with the first condition's training error (plainly visible), 0.1 s into
      // its flight, where the limbs move fastest and the blur shows.
      const stimulus::SourceJump& source = sources.jumps.front();
      stimulus::ErrorSpec spec = c.conditions.front().error_at(c.conditions.front().training_level());
      spec.deseam = c.deseam;
      const double time = source.flight.start_frame * source.motion.frame_time + 0.1;
      drawing().participant_screens(c, participant_texts(c), stimulus::apply_error(source, spec), time, a->out);
    });
  }
}

}  // namespace ballistic::experiment
