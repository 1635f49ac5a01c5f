// Renderer geometry and presentation timing, under Xvfb with Mesa's software renderer. No
// golden images: every check compares pixels with the camera's own projection.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <thread>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include <epoxy/gl.h>

#include "ballistic/display/offscreen.h"
#include "ballistic/display/presenter.h"
#include "ballistic/display/renderer.h"
#include "ballistic/display/window.h"
#include "ballistic/stimulus/synthetic.h"
#include "gl_objects.h"  // display/src: the module's own GL helpers

using namespace ballistic::stimulus;
using namespace ballistic::display;

namespace {

constexpr int kW = 640, kH = 360;
// The studies' window (examples' [display]): the tests of what a participant sees render at it.
constexpr int kStudyW = 1280, kStudyH = 720;

// A ball moving at constant velocity v (m/s) along +X at height 0.6 m, for `seconds`.
Motion moving_ball(double v, double seconds) {
  Motion m;
  m.skeleton.joints.push_back(Joint{"Sphere", -1, {}, {Channel::Xposition, Channel::Yposition, Channel::Zposition}, 0, false});
  m.skeleton.channel_count = 3;
  m.frames = static_cast<int>(seconds * 120) + 1;
  m.values.resize(m.frames * 3);
  for (int f = 0; f < m.frames; ++f) {
    m.values[f * 3] = v * f / 120.0;
    m.values[f * 3 + 1] = 0.6;
    m.values[f * 3 + 2] = 0.0;
  }
  return m;
}

SceneOptions plain(Mode mode = Mode::Human) {
  SceneOptions o;
  o.mode = mode;
  o.blur_samples = 1;
  o.shadows = false;
  o.msaa = 1;
  return o;
}

struct Mask {
  int count = 0, x0 = 1 << 30, y0 = 1 << 30, x1 = -1, y1 = -1;
  double cx = 0, cy = 0;
};

// How much two renders differ at byte offset i (a pixel's red): the sum over its channels.
int pixel_change(const Image& a, const Image& b, std::size_t i) {
  return std::abs(a.rgb[i] - b.rgb[i]) + std::abs(a.rgb[i + 1] - b.rgb[i + 1]) + std::abs(a.rgb[i + 2] - b.rgb[i + 2]);
}

// Pixels where two renders differ.
Mask difference(const Image& a, const Image& b, int threshold = 24) {
  Mask m;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      const std::size_t i = (static_cast<std::size_t>(y) * a.width + x) * 3;
      if (pixel_change(a, b, i) <= threshold) continue;
      ++m.count;
      m.x0 = std::min(m.x0, x); m.x1 = std::max(m.x1, x);
      m.y0 = std::min(m.y0, y); m.y1 = std::max(m.y1, y);
      m.cx += x + 0.5; m.cy += y + 0.5;
    }
  if (m.count) { m.cx /= m.count; m.cy /= m.count; }
  return m;
}

double luminance(const Image& img, glm::dvec2 p) {
  const int x = std::clamp(static_cast<int>(p.x), 0, img.width - 1), y = std::clamp(static_cast<int>(p.y), 0, img.height - 1);
  const std::size_t i = (static_cast<std::size_t>(y) * img.width + x) * 3;
  return 0.2126 * img.rgb[i] + 0.7152 * img.rgb[i + 1] + 0.0722 * img.rgb[i + 2];
}

// Every test here needs a display: scripts/test.sh gives CTest one with xvfb-run.
class DisplayEnvironment : public ::testing::Environment {
 public:
  void SetUp() override {
    if (!std::getenv("DISPLAY")) {
      if (std::getenv("CI")) FAIL() << "no DISPLAY: run the tests under xvfb-run -a";
      GTEST_SKIP() << "no DISPLAY: run under xvfb-run -a";
    }
  }
};
const auto* const kDisplayEnvironment = ::testing::AddGlobalTestEnvironment(new DisplayEnvironment);

Offscreen& offscreen() {
  static Offscreen o;
  return o;
}
Image render_image(const Track& track, double t, int w, int h, const SceneOptions& o) { return offscreen().render(track, t, w, h, o); }
Image render_contact_sheet(const Track& track, int n, int w, int h, const SceneOptions& o = {}) {
  return offscreen().contact_sheet(track, n, w, h, o);
}

}  // namespace

TEST(Render, CharacterLiesInsideItsProjectedJoints) {
  const Track track = make_track(builtin_jump(3));
  const Camera camera;
  for (double t : {0.5, 1.3, 1.45, 1.6, 2.2}) {
    SCOPED_TRACE("t = " + std::to_string(t));
    SceneOptions without = plain();
    without.draw_figure = false;
    const Mask m = difference(render_image(track, t, kW, kH, plain()), render_image(track, t, kW, kH, without));
    ASSERT_GT(m.count, 500);
    std::vector<glm::dvec3> pose(track.joints);
    glm::dvec3 com;
    track.pose_at(t, pose, com);
    // Joints projected; the limbs' thickness (at most 0.15 m from a joint) widens the box.
    double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9, gx0 = 1e9, gy0 = 1e9, gx1 = -1e9, gy1 = -1e9;
    for (const glm::dvec3& p : pose) {
      const glm::dvec2 q = camera.project(p, kW, kH);
      x0 = std::min(x0, q.x); x1 = std::max(x1, q.x); y0 = std::min(y0, q.y); y1 = std::max(y1, q.y);
      for (const glm::dvec3& d : {glm::dvec3(0.15, 0, 0), glm::dvec3(0, 0.15, 0), glm::dvec3(0, 0, 0.15)})
        for (double s : {-1.0, 1.0}) {
          const glm::dvec2 g = camera.project(p + s * d, kW, kH);
          gx0 = std::min(gx0, g.x); gx1 = std::max(gx1, g.x); gy0 = std::min(gy0, g.y); gy1 = std::max(gy1, g.y);
        }
    }
    EXPECT_GE(m.x0, gx0 - 3); EXPECT_LE(m.x1, gx1 + 3);
    EXPECT_GE(m.y0, gy0 - 3); EXPECT_LE(m.y1, gy1 + 3);
    // Every outermost joint is drawn.
    EXPECT_LE(m.x0, x0 + 3); EXPECT_GE(m.x1, x1 - 3);
    EXPECT_LE(m.y0, y0 + 3); EXPECT_GE(m.y1, y1 - 3);
    // A body, not a speck or a slab: 8-80 % of its box.
    const double box = (gx1 - gx0) * (gy1 - gy0);
    EXPECT_GT(m.count, 0.08 * box);
    EXPECT_LT(m.count, 0.8 * box);
  }
}

// Every pixel the figure changes lies on one of its parts: inside a joint's ball as projected,
// or nearer a limb's projected axis than its larger radius (plus 2 px for the anti-aliasing and
// the perspective); a limb of no length has no outline of its own. Without blur, shadow or head
// (drawn to its own rule), in the crouch, at take-off and in flight, with a bone of no length
// added at the smallest ball (a fingertip), four times as wide. (Bones of no length, as CMU's hips
// have, once drew a slab 2 r wide and 1.4 r long round their joint.)
TEST(Render, EveryDrawnPixelLiesOnAPart) {
  Track track = make_track(builtin_jump(1));
  track.head = track.head_end = -1;
  int tip = -1;
  for (int j = 0; j < track.joints; ++j)
    if (track.joint_radius[j] > 0 && (tip < 0 || track.joint_radius[j] < track.joint_radius[tip])) tip = j;
  ASSERT_GE(tip, 0);
  track.bones.push_back({tip, tip, 4 * track.joint_radius[tip], 4 * track.joint_radius[tip]});
  const Camera camera;
  const int w = kStudyW, h = kStudyH;
  SceneOptions without = plain();
  without.draw_figure = false;
  const Image empty = render_image(track, 0.5, w, h, without);
  for (double t : {0.9, 1.3, 1.5}) {
    SCOPED_TRACE("t = " + std::to_string(t));
    std::vector<glm::dvec3> pose(track.joints);
    glm::dvec3 com;
    track.pose_at(t, pose, com);
    const auto pixels_for = [&](const glm::dvec3& p, double r) {  // a radius r (m) at p, in pixels
      return glm::length(camera.project(p + glm::dvec3(0, r, 0), w, h) - camera.project(p, w, h));
    };
    const auto on_a_part = [&](glm::dvec2 q) {
      for (int j = 0; j < track.joints; ++j)
        if (track.joint_radius[j] > 0 && glm::length(q - camera.project(pose[j], w, h)) <= pixels_for(pose[j], track.joint_radius[j]) + 2)
          return true;
      for (const Track::Bone& b : track.bones) {
        const glm::dvec2 a = camera.project(pose[b.from], w, h), e = camera.project(pose[b.to], w, h);
        const double l2 = glm::dot(e - a, e - a);
        if (l2 < 1e-6) continue;
        const double u = std::clamp(glm::dot(q - a, e - a) / l2, 0.0, 1.0);
        const double r = std::max(pixels_for(pose[b.from], b.r0), pixels_for(pose[b.to], b.r1));
        if (glm::length(q - (a + u * (e - a))) <= r + 2) return true;
      }
      return false;
    };
    const Image drawn = render_image(track, t, w, h, plain());
    int changed = 0, stray = 0;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const std::size_t i = (static_cast<std::size_t>(y) * w + x) * 3;
        if (pixel_change(drawn, empty, i) <= 6) continue;
        ++changed;
        stray += on_a_part({x + 0.5, y + 0.5}) ? 0 : 1;
      }
    ASSERT_GT(changed, 2000);
    EXPECT_EQ(stray, 0) << "of " << changed << " pixels drawn";
  }
}

// The built-in jumps have CMU's skeleton, whose hip joints, lower back, neck and shoulders sit
// on their parents: those bones have no length, so the track leaves them out and gives their
// radii to the joints' balls (the hip joints' 0.14 m, the end of the hips' bone).
TEST(Track, BonesOfNoLengthAreLeftToTheirJointsBalls) {
  const Motion jump = builtin_jump(1);
  const Track track = make_track(jump);
  std::vector<glm::dvec3> pose(track.joints);
  glm::dvec3 com;
  track.pose_at(0.0, pose, com);
  ASSERT_GT(track.bones.size(), 10u);
  for (const Track::Bone& b : track.bones) EXPECT_GT(glm::length(pose[b.to] - pose[b.from]), 0.01) << jump.skeleton.joints[b.to].name;
  const int hip = jump.skeleton.find("LHipJoint");
  ASSERT_GE(hip, 0);
  EXPECT_TRUE(std::none_of(track.bones.begin(), track.bones.end(), [&](const Track::Bone& b) { return b.to == hip; }));
  EXPECT_DOUBLE_EQ(track.joint_radius[hip], 0.14);
}

TEST(Render, SphereIsADiscAtTheProjectedCentreOfMassInFlightAndOnTheGroundBefore) {
  const Track track = make_track(builtin_jump(2));
  const Camera camera;
  SceneOptions ball = plain(Mode::Sphere), none = ball;
  none.draw_figure = false;
  EXPECT_NEAR(track.sphere_at(0.4).y, track.sphere_radius, 1e-9);  // at rest on the ground before its launch
  for (double t : {0.4, 1.35, 1.5, 1.62}) {
    const Mask m = difference(render_image(track, t, kW, kH, ball), render_image(track, t, kW, kH, none));
    std::vector<glm::dvec3> pose(track.joints);
    glm::dvec3 com;
    track.pose_at(t, pose, com);
    if (t > 1.3) {
      EXPECT_NEAR(glm::length(track.sphere_at(t) - com), 0.0, 1e-9) << t;  // in flight
    }
    const glm::dvec2 c = camera.project(track.sphere_at(t), kW, kH);
    EXPECT_NEAR(m.cx, c.x, 2.0) << t;
    EXPECT_NEAR(m.cy, c.y, 2.0) << t;
    // Round: its box is as wide as it is high, and filled like a disc (pi / 4).
    const double w = m.x1 - m.x0 + 1, h = m.y1 - m.y0 + 1;
    EXPECT_NEAR(w / h, 1.0, 0.15) << t;
    EXPECT_NEAR(m.count / (w * h), M_PI / 4, 0.08) << t;
  }
}

TEST(Render, ShadowDarkensTheGroundUnderTheBody) {
  const Track track = make_track(builtin_jump(4));
  const Camera camera;
  SceneOptions lit = plain(), unlit = plain();
  lit.shadows = true;
  const double t = 1.45;
  const Image with = render_image(track, t, kW, kH, lit), without = render_image(track, t, kW, kH, unlit);
  std::vector<glm::dvec3> pose(track.joints);
  glm::dvec3 com;
  track.pose_at(t, pose, com);
  // Where the light through the centre of mass meets the ground.
  const glm::dvec3 l = glm::normalize(lit.light_direction);
  const glm::dvec3 hit = com + (-com.y / l.y) * l;
  const glm::dvec2 p = camera.project(hit, kW, kH);
  EXPECT_LT(luminance(with, p), 0.8 * luminance(without, p));
  // Far from the body the ground is untouched.
  const glm::dvec2 far = camera.project({hit.x + 2.5, 0.0, hit.z + 1.0}, kW, kH);
  EXPECT_NEAR(luminance(with, far), luminance(without, far), 2.0);
}

TEST(Render, MotionBlurWidensTheSilhouetteAlongTheMotionMoreWhenFaster) {
  const auto widening = [](double v) {
    const Track track = make_track(moving_ball(v, 1.0));
    SceneOptions sharp = plain(Mode::Sphere), blurred = sharp;
    blurred.blur_samples = 4;
    // Each against the empty scene with the same sampling (blur samples are also pixel samples).
    const auto empty = [&](SceneOptions o) {
      o.draw_figure = false;
      return render_image(track, 0.5, kW, kH, o);
    };
    const Mask a = difference(render_image(track, 0.5, kW, kH, sharp), empty(sharp), 12);
    const Mask b = difference(render_image(track, 0.5, kW, kH, blurred), empty(blurred), 12);
    EXPECT_NEAR(b.y1 - b.y0, a.y1 - a.y0, 2);  // not across it
    return (b.x1 - b.x0) - (a.x1 - a.x0);
  };
  const int slow = widening(1.0), fast = widening(4.0);
  EXPECT_GT(slow, 0);
  EXPECT_GT(fast, slow + 4);
}

TEST(Render, SkyAboveAndGroundBelowTheHorizon) {
  const Track track = make_track(builtin_jump(1));
  SceneOptions o = plain();
  o.draw_figure = false;
  const Image img = render_image(track, 0.0, kW, kH, o);
  const Camera camera;
  // The ground's far edge (150 m away) makes the horizon; 50 m away it is ground for sure.
  const double horizon = camera.project({0.75, 0.0, -150.0}, kW, kH).y;
  const double ground = camera.project({0.75, 0.0, -50.0}, kW, kH).y;
  ASSERT_GT(horizon, 10);
  ASSERT_LT(ground, kH - 10);
  const auto rgb = [&](int x, int y) {
    const std::size_t i = (static_cast<std::size_t>(y) * kW + x) * 3;
    return glm::ivec3(img.rgb[i], img.rgb[i + 1], img.rgb[i + 2]);
  };
  for (int x : {5, kW / 2, kW - 5}) {
    for (int y = 0; y < horizon - 3; y += 7) {
      const glm::ivec3 c = rgb(x, y);
      EXPECT_GT(c.b, c.g) << x << "," << y;  // blue sky
    }
    for (int y = static_cast<int>(ground) + 3; y < kH; y += 7) {
      const glm::ivec3 c = rgb(x, y);
      EXPECT_GT(c.g, c.b) << x << "," << y;  // green ground
    }
  }
}

TEST(Present, FramesAndDurationFollowTheContent) {
  WindowOptions wo;
  wo.width = 320;
  wo.height = 180;
  wo.visible = false;
  Window window(wo);  // a second window, current from here on
  SceneOptions o = plain(Mode::Sphere);
  Renderer renderer(320, 180, o);
  const Track track = make_track(moving_ball(1.0, 0.5));  // 0.5 s: 16 frames at 30 Hz
  PresentOptions p;
  p.refresh_rate = 60.0;
  // On the real clock only what does not depend on the machine's load is checked.
  const PresentationReport real = present(window, renderer, track, p);
  EXPECT_EQ(real.content_frames, 16);
  EXPECT_EQ(real.refreshes, 32);
  ASSERT_EQ(real.flip_times.size(), 16u);
  // On a simulated clock where drawing a frame takes 3 ms, the timing is exact.
  double t = 100.0;
  p.clock.now = [&t] { return t; };
  p.clock.wait_until = [&t](double until) { t = std::max(t, until); };
  p.before_flip = [&t](int) { t += 0.003; };
  const PresentationReport r = present(window, renderer, track, p);
  EXPECT_EQ(r.content_frames, 16);
  EXPECT_EQ(r.refreshes, 32);
  EXPECT_EQ(r.late_frames, 0);
  EXPECT_NEAR(r.duration, 16 / 30.0, 1e-9);
  ASSERT_EQ(r.flip_times.size(), 16u);
  for (std::size_t i = 1; i < r.flip_times.size(); ++i) EXPECT_NEAR(r.flip_times[i] - r.flip_times[i - 1], 1 / 30.0, 1e-9);
  // Frames delayed by 70 ms are counted late, shown late, and the later frames keep their holds.
  p.before_flip = [&t](int f) { t += f == 5 || f == 11 ? 0.070 : 0.003; };
  const PresentationReport late = present(window, renderer, track, p);
  EXPECT_EQ(late.late_frames, 2);
  EXPECT_EQ(late.content_frames, 16);
  EXPECT_NEAR(late.flip_times[5] - late.flip_times[4], 0.070, 1e-9);
  // Frame 5 came 36.7 ms past its deadline: the grid moves on by two whole refreshes, so frame 6
  // flips 2 + 2 refreshes (0.1 s) after frame 4.
  EXPECT_NEAR(late.flip_times[6] - late.flip_times[4], 0.1, 1e-9);
}

// The timing check against closed forms on a simulated clock: a content rate that is not the
// refresh rate over a whole number is refused with the rate it would play at; frames that take
// longer to draw than the content's frame time are refused; otherwise it passes.
TEST(Present, TimingCheckRefusesWhatTheDisplayCannotShow) {
  double t = 0, cost = 0.010;
  PresentClock clock;
  clock.now = [&t] { return t; };
  const auto draw = [&] { t += cost; };
  const TimingCheck ok = check_timing(30.0, 60.0, draw, 30, clock);
  EXPECT_TRUE(ok.ok()) << ok.problem;
  EXPECT_EQ(ok.hold, 2);
  EXPECT_DOUBLE_EQ(ok.presented_rate, 30.0);
  EXPECT_NEAR(ok.drawn_rate, 100.0, 1e-6);
  const TimingCheck uneven = check_timing(25.0, 60.0, draw, 30, clock);  // held 2 refreshes: 30 Hz
  EXPECT_FALSE(uneven.ok());
  EXPECT_DOUBLE_EQ(uneven.presented_rate, 30.0);
  EXPECT_NE(uneven.problem.find("25.0 Hz content would be shown at 30.0 Hz"), std::string::npos) << uneven.problem;
  const TimingCheck fast = check_timing(120.0, 60.0, draw, 30, clock);  // faster than the refresh
  EXPECT_FALSE(fast.ok());
  EXPECT_NE(fast.problem.find("shown at 60.0 Hz"), std::string::npos) << fast.problem;
  cost = 0.050;  // 20 frames/s against 30 Hz content
  const TimingCheck slow = check_timing(30.0, 60.0, draw, 30, clock);
  EXPECT_FALSE(slow.ok());
  EXPECT_NEAR(slow.drawn_rate, 20.0, 1e-6);
  EXPECT_NE(slow.problem.find("50.0 ms to draw"), std::string::npos) << slow.problem;
  cost = 0.030;  // 33 frames/s: enough
  EXPECT_TRUE(check_timing(30.0, 60.0, draw, 30, clock).ok());
  EXPECT_TRUE(check_timing(24.0, 72.0, draw, 30, clock).ok());  // film on a 72 Hz display: held 3
}

TEST(Render, BadSizesAreRefused) {
  const Track track = make_track(builtin_jump(1));
  EXPECT_THROW(render_image(track, 0.0, 0, 100, {}), std::invalid_argument);
  EXPECT_THROW(render_contact_sheet(track, 0, 640, 360), std::invalid_argument);
  SceneOptions o;
  o.blur_samples = 3;  // slices share a pixel's samples: 1, 2 or 4
  EXPECT_THROW(render_image(track, 0.0, kW, kH, o), std::invalid_argument);
  o = {};
  o.shadow_size = 0;
  EXPECT_THROW(render_image(track, 0.0, kW, kH, o), std::invalid_argument);
}

// Each frame redraws only where the figure and its shadow can be: what the previous frame drew
// must be gone, so a reused renderer gives exactly what a fresh one does.
TEST(Render, AFrameLeavesNoTraceInTheNext) {
  offscreen().make_current();
  const Track track = make_track(builtin_jump(1));
  const SceneOptions o;  // shadows, blur and anti-aliasing on
  Renderer reused(kW, kH, o), fresh(kW, kH, o);
  std::vector<std::uint8_t> before, after, expected;
  reused.draw(track, 1.30);
  reused.read_rgb(before);
  reused.draw(track, 1.75);
  reused.read_rgb(after);
  fresh.draw(track, 1.75);
  fresh.read_rgb(expected);
  EXPECT_NE(before, after);
  EXPECT_EQ(after, expected);
}

namespace {

// Live GL objects of each kind in this context, found by asking about every name up to 4096.
struct GlCounts {
  int buffers = 0, vertex_arrays = 0, textures = 0, framebuffers = 0, renderbuffers = 0, programs = 0, shaders = 0;
  int total() const { return buffers + vertex_arrays + textures + framebuffers + renderbuffers + programs + shaders; }
  friend bool operator==(const GlCounts&, const GlCounts&) = default;
};

GlCounts live_gl_objects() {
  GlCounts c;
  for (GLuint n = 1; n < 4096; ++n) {
    c.buffers += glIsBuffer(n) == GL_TRUE;
    c.vertex_arrays += glIsVertexArray(n) == GL_TRUE;
    c.textures += glIsTexture(n) == GL_TRUE;
    c.framebuffers += glIsFramebuffer(n) == GL_TRUE;
    c.renderbuffers += glIsRenderbuffer(n) == GL_TRUE;
    c.programs += glIsProgram(n) == GL_TRUE;
    c.shaders += glIsShader(n) == GL_TRUE;
  }
  return c;
}

}  // namespace

// The shadow map is made after the programs, meshes and instance buffers: a shadow size the
// renderer refuses there makes the constructor throw half-way, and what it made must go.
TEST(GlObjects, ARendererThatThrowsHalfWayLeavesNothingAllocated) {
  offscreen().make_current();
  const GlCounts before = live_gl_objects();
  {
    const Renderer alive(kW, kH, SceneOptions{});
    const GlCounts during = live_gl_objects();
    EXPECT_GE(during.programs - before.programs, 6);
    EXPECT_GE(during.framebuffers - before.framebuffers, 4);
    EXPECT_GE(during.textures - before.textures, 3);
    EXPECT_GE(during.buffers - before.buffers, 10);
  }
  EXPECT_EQ(live_gl_objects(), before) << "a destroyed renderer keeps objects";
  SceneOptions o;
  o.shadow_size = 32;
  try {
    Renderer failing(kW, kH, o);
    FAIL() << "a shadow size of 32 texels was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("shadow size"), std::string::npos) << e.what();
  }
  const GlCounts after = live_gl_objects();
  EXPECT_EQ(after.total(), before.total()) << "programs " << after.programs - before.programs << ", buffers "
                                           << after.buffers - before.buffers << ", vertex arrays "
                                           << after.vertex_arrays - before.vertex_arrays << " left behind";
}

TEST(GlObjects, ShaderFailuresCarryTheDriversLog) {
  offscreen().make_current();
  const GlCounts before = live_gl_objects();
  const char* vs = "void main() { gl_Position = vec4(0.0); }\n";
  // Compiles, but a program needs a main(): the linker says so.
  const char* fs_without_main = "out vec4 o;\nvoid shade_only() { o = vec4(1.0); }\n";
  try {
    ballistic::display::detail::link_program(vs, fs_without_main);
    FAIL() << "linked";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("does not link"), std::string::npos) << what;
    EXPECT_NE(what.find("main"), std::string::npos) << "no driver log in: " << what;
  }
  try {
    ballistic::display::detail::link_program(vs, "void main() { undeclared_thing = 1.0; }\n");
    FAIL() << "compiled";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("fragment shader does not compile"), std::string::npos) << what;
    EXPECT_NE(what.find("undeclared_thing"), std::string::npos) << "no driver log in: " << what;
  }
  EXPECT_EQ(live_gl_objects(), before);
}

// Issue 12, item 5: the checker and its lines are filtered over each pixel's footprint, so the
// ground fades to its mean towards the horizon instead of aliasing into moire. Beyond 50 m a
// pixel's footprint is longer than two squares (1 m), so a filtered ground is nearly uniform
// there: neighbouring pixels differ by a small fraction of the checker's contrast near the camera,
// where point sampling gives differences of the contrast's order.
TEST(Render, GroundFadesToItsMeanTowardsTheHorizon) {
  const Track track = make_track(builtin_jump(1));
  const int w = kStudyW, h = kStudyH;
  const Camera camera;
  const int top = static_cast<int>(std::ceil(camera.project({0.75, 0.0, -150.0}, w, h).y)) + 2;
  const int bottom = static_cast<int>(camera.project({0.75, 0.0, -50.0}, w, h).y);
  const int near_top = static_cast<int>(camera.project({0.75, 0.0, -1.0}, w, h).y);
  ASSERT_GT(bottom - top, 5);
  ASSERT_LT(near_top, h - 20);
  for (const int msaa : {1, 4}) {
    SCOPED_TRACE("msaa " + std::to_string(msaa));
    SceneOptions o = plain();
    o.draw_figure = false;
    o.msaa = msaa;
    const Image img = render_image(track, 0.0, w, h, o);
    double lo = 1e9, hi = -1e9;
    for (int y = near_top; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const double l = luminance(img, {x + 0.5, y + 0.5});
        lo = std::min(lo, l), hi = std::max(hi, l);
      }
    const double contrast = hi - lo;
    ASSERT_GT(contrast, 20);  // the checker is there near the camera
    double step = 0;
    int n = 0;
    for (int y = top; y < bottom; ++y)
      for (int x = 0; x + 1 < w; ++x, ++n) {
        const double l = luminance(img, {x + 0.5, y + 0.5});
        step += std::abs(luminance(img, {x + 1.5, y + 0.5}) - l) + std::abs(luminance(img, {x + 0.5, y + 1.5}) - l);
      }
    EXPECT_LT(step / n, 0.05 * contrast);
    std::printf("near the horizon: mean neighbour step %.2f, %.1f %% of the checker's contrast (%.0f)\n", step / n, 100 * step / n / contrast, contrast);
  }
}


namespace {

// A hand-sized limb (radius 2.5 cm, the figure's hands and toes; the narrowest it draws) standing
// upright against the sky, crossing the view along +X at `speed` m/s.
Track crossing_limb(double speed) {
  Track t;
  t.frames = 121;
  t.joints = 2;
  t.joint_radius = {0.025, 0.025};  // its joints' balls, outside the rows measured
  t.bones = {{0, 1, 0.025, 0.025}};
  for (int f = 0; f < t.frames; ++f) {
    const double x = speed * f * t.frame_time - 0.5 * speed * t.duration() + 0.75;
    t.positions.push_back({x, 1.55, 0.0});
    t.positions.push_back({x, 2.0, 0.0});
    t.com.push_back({x, 1.8, 0.0});
    t.sphere.push_back({x, 1.8, 0.0});
  }
  return t;
}

// The smear's profile along the motion: for each column, the mean difference from the empty
// sky over the rows of the limb's middle.
std::vector<double> smear_profile(const Image& with, const Image& without, int y0, int y1) {
  std::vector<double> profile(with.width, 0.0);
  for (int x = 0; x < with.width; ++x)
    for (int y = y0; y < y1; ++y) {
      const std::size_t i = (static_cast<std::size_t>(y) * with.width + x) * 3;
      for (int c = 0; c < 3; ++c) profile[x] += std::abs(with.rgb[i + c] - without.rgb[i + c]) / static_cast<double>(y1 - y0);
    }
  return profile;
}

// The deepest dip inside the profile's run above half its peak: how far a column falls below
// the lower of the highest values on either side of it, in parts of the peak.
double deepest_dip(const std::vector<double>& p) {
  const double peak = *std::max_element(p.begin(), p.end());
  std::size_t first = 0, last = p.size() - 1;
  while (first < p.size() && p[first] < 0.5 * peak) ++first;
  while (last > first && p[last] < 0.5 * peak) --last;
  double deepest = 0;
  for (std::size_t x = first; x <= last; ++x) {
    const double left = *std::max_element(p.begin() + first, p.begin() + x + 1);
    const double right = *std::max_element(p.begin() + x, p.begin() + last + 1);
    deepest = std::max(deepest, (std::min(left, right) - p[x]) / peak);
  }
  return deepest;
}

}  // namespace

// A track drawn at the defaults (blur, MSAA; no shadow) in `mode` at t = 0.5 s, and its smear along
// rows [top, bottom): the profile's peak, how long the smear is (m, columns above 5 % of the
// peak, at the track's depth), and its deepest dip (in parts of the peak).
struct Smear {
  double peak = 0, length = 0, dip = 0;
};

Smear smear_at_defaults(const Track& track, Mode mode, int top, int bottom) {
  SceneOptions o;
  o.mode = mode;
  o.shadows = false;
  SceneOptions empty = o;
  empty.draw_figure = false;
  const int w = kStudyW, h = kStudyH;
  const std::vector<double> profile =
      smear_profile(render_image(track, 0.5, w, h, o), render_image(track, 0.5, w, h, empty), top, bottom);
  Smear s;
  s.peak = *std::max_element(profile.begin(), profile.end());
  int run = 0;
  for (double v : profile) run += v > 0.05 * s.peak;
  const Camera camera;
  s.length = run / (camera.project({1.0, 1.8, 0.0}, w, h).x - camera.project({0.0, 1.8, 0.0}, w, h).x);
  s.dip = deepest_dip(profile);
  return s;
}

// issue 12, Done 6: a limb crossing the view at the fastest built-in take-off speed leaves one
// smear, not copies: at the default blur (2 slices of a 1/40 s exposure, 4x MSAA) the smear is
// longer than the limb is wide, and no column inside it falls more than 10 % of its peak below
// its neighbours. (Drawn at 4 instants instead, the copies of a hand at 2.7 m/s stood apart:
// dips of 41 %.)
TEST(Render, AFastLimbLeavesOneSmearNotCopies) {
  double speed = 0;
  for (const SyntheticJumpParams& p : builtin_jump_params()) speed = std::max(speed, std::hypot(p.takeoff_horizontal, p.takeoff_vertical));
  ASSERT_GT(speed, 2.0);
  const Camera camera;
  const int top = static_cast<int>(camera.project({0.75, 1.85, 0.0}, kStudyW, kStudyH).y), bottom = static_cast<int>(camera.project({0.75, 1.7, 0.0}, kStudyW, kStudyH).y);
  ASSERT_GT(bottom - top, 10);
  const Smear smear = smear_at_defaults(crossing_limb(speed), Mode::Human, top, bottom);
  ASSERT_GT(smear.peak, 20.0);
  // Longer than the limb is wide: the exposure moves it speed / 40 m.
  EXPECT_GT(smear.length, 0.05 + 0.8 * speed / 40.0);
  std::printf("speed %.2f m/s, smear %.3f m, deepest dip %.1f %% of the peak\n", speed, smear.length, 100 * smear.dip);
  EXPECT_LE(smear.dip, 0.10);
}

// The same for a ball: one of 10 cm at 16 m/s, which moves its own width in each half of the
// exposure, leaves one smear along the rows through its middle, as long as it moves. (The studies' sphere is bigger
// and slower; this is the balls' coverage put to the test.)
TEST(Render, AFastBallLeavesOneSmearNotCopies) {
  Track track = crossing_limb(16.0);
  track.sphere_radius = 0.1;
  const Camera camera;
  // 32 rows round the middle (0.7 of the radius either way): whole periods of the dither's 8.
  const int middle = static_cast<int>(camera.project({0.75, 1.8, 0.0}, kStudyW, kStudyH).y);
  ASSERT_GT(camera.project({0.75, 1.8, 0.0}, kStudyW, kStudyH).y - camera.project({0.75, 1.9, 0.0}, kStudyW, kStudyH).y, 20.0);  // the radius, px
  const Smear smear = smear_at_defaults(track, Mode::Sphere, middle - 16, middle + 16);
  ASSERT_GT(smear.peak, 20.0);
  EXPECT_GT(smear.length, 0.2 + 0.8 * 16.0 / 40.0);  // its width and most of its move
  std::printf("ball at 16 m/s: deepest dip %.1f %% of the peak\n", 100 * smear.dip);
  EXPECT_LE(smear.dip, 0.10);
}
