#include "ballistic/stimulus/resample.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace ballistic::stimulus {

void resample(const Motion& m, double fps, Motion& out) {
  if (!(fps > 0.0) || !std::isfinite(fps))
    throw std::invalid_argument("resample: frame rate must be positive, got " + std::to_string(fps));
  if (m.frames < 1) throw std::invalid_argument("resample: the motion has no frames");
  const double step = 1.0 / (fps * m.frame_time);  // source frames per output frame
  const int frames = static_cast<int>(std::floor((m.frames - 1) / step + 1e-9)) + 1;
  const int cc = m.skeleton.channel_count;
  if (&out != &m) out.skeleton = m.skeleton;
  out.metres_per_unit = m.metres_per_unit;
  std::vector<double> values(static_cast<std::size_t>(frames) * cc);
  for (int j = 0; j < frames; ++j) {
    const double s = j * step;
    int i0 = static_cast<int>(std::floor(s + 1e-9));
    if (i0 > m.frames - 1) i0 = m.frames - 1;
    double w = s - i0;
    if (w < 1e-9) w = 0.0;
    const int i1 = i0 + 1 < m.frames ? i0 + 1 : i0;
    const auto a = m.frame(i0), b = m.frame(i1);
    double* o = values.data() + static_cast<std::size_t>(j) * cc;
    for (const Joint& joint : m.skeleton.joints)
      for (std::size_t k = 0; k < joint.channels.size(); ++k) {
        const int c = joint.first_channel + static_cast<int>(k);
        double d = b[c] - a[c];
        if (is_rotation(joint.channels[k])) d = std::remainder(d, 360.0);
        o[c] = w == 0.0 ? a[c] : a[c] + w * d;
      }
  }
  out.values = std::move(values);
  out.frames = frames;
  out.frame_time = 1.0 / fps;
}

Motion resample(const Motion& m, double fps) {
  Motion out;
  resample(m, fps, out);
  return out;
}

}  // namespace ballistic::stimulus
