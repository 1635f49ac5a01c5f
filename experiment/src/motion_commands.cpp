// synth, inspect, perturb and sphere: the motion-file subcommands.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "ballistic/experiment/commands.h"
#include "cli_checks.h"
#include "ballistic/core/atomic_file.h"
#include "ballistic/stimulus/bvh.h"
#include "ballistic/stimulus/perturb.h"
#include "ballistic/stimulus/resample.h"
#include "ballistic/stimulus/source_jump.h"
#include "ballistic/stimulus/sphere.h"
#include "ballistic/stimulus/synthetic.h"

namespace ballistic::experiment {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// A library exception about a file becomes "FILE: message".
template <class F>
auto about(const fs::path& file, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const stimulus::BvhError&) {
    throw;  // already names file and line
  } catch (const CommandError&) {
    throw;
  } catch (const std::exception& e) {
    throw CommandError(file.string() + ": " + e.what());
  }
}

stimulus::SourceJump load_source(const fs::path& file, const stimulus::SourceJumpOptions& options) {
  stimulus::Motion m = stimulus::read_bvh(file);
  return about(file, [&] { return stimulus::prepare_source(std::move(m), options); });
}

json describe(const fs::path& file, const stimulus::SourceJump& s) {
  const stimulus::Motion& m = s.motion;
  int joints = 0, end_sites = 0;
  for (const stimulus::Joint& j : m.skeleton.joints) (j.end_site ? end_sites : joints)++;
  const auto cols = m.skeleton.root_position_columns();
  const int T = s.flight.start_frame;
  // Root velocity at the flight's first frame by central differences, as CMU's manifest gives it.
  const auto root = [&](int f) {
    auto r = m.frame(f);
    return glm::dvec3(r[cols[0]], r[cols[1]], r[cols[2]]);
  };
  const glm::dvec3 v = (root(T + 1) - root(T - 1)) / (2.0 * m.frame_time);
  const glm::dvec3 dir = s.com_fit.direction();
  return json{
      {"file", file.string()},
      {"frames", m.frames},
      {"fps", m.fps()},
      {"frame_time_s", m.frame_time},
      {"duration_s", (m.frames - 1) * m.frame_time},
      {"joints", joints},
      {"end_sites", end_sites},
      {"channels", m.skeleton.channel_count},
      {"ground_m", s.ground},
      {"flights", s.flight_count},
      {"flight_start_frame", s.flight.start_frame},
      {"flight_end_frame", s.flight.end_frame},
      {"flight_duration_s", s.flight.duration(m.frame_time)},
      {"takeoff_velocity", {{"horizontal", std::hypot(v.x, v.z)}, {"vertical", v.y}}},
      {"com_takeoff_velocity",
       {{"horizontal", s.com_fit.horizontal_speed()}, {"vertical", s.com_fit.vertical_velocity}}},
      {"com_gravity", s.com_fit.gravity},
      {"root_gravity", s.root_fit.gravity},
      {"jump_direction", {dir.x, dir.y, dir.z}},
  };
}

void print_summary(const json& j) {
  std::printf("%s: %d frames at %.1f Hz, %d joints; flight frames %d-%d (%.3f s); takeoff root velocity "
              "%.2f m/s horizontal, %.2f m/s vertical; centre-of-mass gravity %.2f m/s^2\n",
              j["file"].get<std::string>().c_str(), j["frames"].get<int>(), j["fps"].get<double>(),
              j["joints"].get<int>(), j["flight_start_frame"].get<int>(), j["flight_end_frame"].get<int>(),
              j["flight_duration_s"].get<double>(), j["takeoff_velocity"]["horizontal"].get<double>(),
              j["takeoff_velocity"]["vertical"].get<double>(), j["com_gravity"].get<double>());
}

void check_output_path(const fs::path& out) {
  std::error_code ec;
  if (fs::is_directory(out, ec)) throw CommandError(out.string() + ": is a directory, expected a file name");
  const fs::path parent = out.parent_path();
  if (!parent.empty() && !fs::is_directory(parent, ec))
    throw CommandError(out.string() + ": folder " + parent.string() + " does not exist");
}

void add_synth_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("synth", "Write the 7 built-in synthetic jumps as BVH (jump01.bvh ... jump07.bvh)");
  auto out = std::make_shared<std::string>();
  cmd->add_option("--out", *out, "Folder to write them into (created if missing)")->required()->check(non_empty());
  cmd->callback([out] {
    std::error_code ec;
    fs::create_directories(*out, ec);
    if (ec) throw CommandError(*out + ": cannot create folder (" + ec.message() + ")");
    const int n = static_cast<int>(stimulus::builtin_jump_params().size());
    for (int i = 1; i <= n; ++i) {
      char name[32];
      std::snprintf(name, sizeof name, "jump%02d.bvh", i);
      core::write_file_atomically(fs::path(*out) / name, stimulus::format_bvh(stimulus::builtin_jump(i)));
    }
    std::printf("wrote %d built-in jumps to %s\n", n, out->c_str());
  });
}

void add_inspect_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("inspect", "Describe a BVH jump: frames, flight phase, takeoff velocity");
  struct Args { std::string file; bool json = false; stimulus::SourceJumpOptions options; };
  auto a = std::make_shared<Args>();
  cmd->add_option("FILE", a->file, "BVH file")->required();
  cmd->add_flag("--json", a->json, "Print one JSON object");
  cmd->add_option("--clearance", a->options.flight.clearance, "Flight threshold above the ground, metres")
      ->capture_default_str()->check(CLI::Range(0.001, 1.0));
  cmd->callback([a] {
    const stimulus::SourceJump s = load_source(a->file, a->options);
    const json j = describe(a->file, s);
    if (a->json) std::printf("%s\n", j.dump(2).c_str());
    else print_summary(j);
  });
}

struct PerturbArgs {
  std::string file, out, error, deseam = "paper";
  double magnitude = NAN, vertical = NAN, fps = 0.0;
};

stimulus::ErrorSpec perturb_spec(const PerturbArgs& a) {
  const stimulus::ErrorVariety variety = stimulus::parse_variety(a.error);
  const bool two_parts = stimulus::traits(variety).two_parts();
  if (!two_parts && !std::isnan(a.vertical)) throw CommandError("--vertical goes only with a two-part error (--error composite)");
  if (two_parts && std::isnan(a.vertical)) throw CommandError("--error " + a.error + " needs --vertical E2 (m/s)");
  return stimulus::make_error(variety, a.magnitude, two_parts ? a.vertical : 0.0);
}

void add_perturb_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("perturb", "Add a physics error to a jump's flight phase (paper appendix)");
  auto a = std::make_shared<PerturbArgs>();
  cmd->add_option("FILE", a->file, "Source BVH file")->required();
  static const std::string varieties = stimulus::variety_names();
  cmd->add_option("--error", a->error, varieties)->required()->check(parses_as([](const std::string& s) {
    if (stimulus::parse_variety(s) == stimulus::ErrorVariety::None) throw std::invalid_argument("give " + varieties);
  }));
  cmd->add_option("--magnitude", a->magnitude,
                  "m/s for velocity errors (signed: + along the jump, up, or to the left across it; composite: the "
                  "horizontal part); for gravity the new constant G' in m/s^2, e.g. -12")->required();
  cmd->add_option("--vertical", a->vertical, "Composite only: the vertical part, m/s");
  cmd->add_option("--out", a->out, "Output BVH file")->required()->check(non_empty());
  cmd->add_option("--fps", a->fps, "Resample the output to this rate, Hz (default: the capture rate)")->check(CLI::Range(1.0, 1000.0));
  cmd->add_option("--deseam", a->deseam,
                  "Where a vertical or gravity error's landing seam is closed: paper (the appendix's cubic inside the "
                  "flight, from 0.2 s to landing) or after-landing (the flight stays ballistic; the 0.1 s after landing rejoin)")
      ->capture_default_str()->check(CLI::IsMember({"paper", "after-landing"}));
  cmd->callback([a] {
    stimulus::ErrorSpec spec = perturb_spec(*a);
    spec.deseam = stimulus::parse_deseam(a->deseam);
    if (a->fps < 0.0 || !std::isfinite(a->fps)) throw CommandError("--fps must be a positive rate in Hz");
    validate(spec);
    check_output_path(a->out);
    const stimulus::SourceJump s = load_source(a->file, {});
    stimulus::Motion out = about(a->file, [&] { return stimulus::apply_error(s, spec); });
    if (a->fps > 0.0) out = resample(out, a->fps);
    core::write_file_atomically(a->out, stimulus::format_bvh(out));
    std::printf("wrote %s: %s error, %d frames at %.1f Hz\n", a->out.c_str(), std::string(stimulus::variety_name(spec.variety)).c_str(),
                out.frames, out.fps());
  });
}

void add_sphere_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("sphere", "Write the sphere stimulus of a motion (on its centre of mass in flight, at rest on the ground before and after) as a one-joint BVH");
  struct Args { std::string file, out; };
  auto a = std::make_shared<Args>();
  cmd->add_option("FILE", a->file, "BVH file")->required();
  cmd->add_option("--out", a->out, "Output BVH file")->required()->check(non_empty());
  cmd->callback([a] {
    check_output_path(a->out);
    const stimulus::Motion m = stimulus::read_bvh(a->file);
    const stimulus::Motion s = about(a->file, [&] { return stimulus::sphere_motion(m); });
    core::write_file_atomically(a->out, stimulus::format_bvh(s));
    std::printf("wrote %s: sphere on the centre-of-mass path in flight, %d frames\n", a->out.c_str(), s.frames);
  });
}

}  // namespace

void add_motion_commands(CLI::App& app) {
  add_synth_command(app);
  add_inspect_command(app);
  add_perturb_command(app);
  add_sphere_command(app);
}

}  // namespace ballistic::experiment
