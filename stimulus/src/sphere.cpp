#include "ballistic/stimulus/sphere.h"

namespace ballistic::stimulus {

Motion sphere_motion(const Motion& m, ComModel model) {
  const auto path = centre_of_mass_path(m, model);
  Motion s;
  s.skeleton.joints.push_back(Joint{"Sphere", -1, {}, {Channel::Xposition, Channel::Yposition, Channel::Zposition}, 0, false});
  s.skeleton.channel_count = 3;
  s.frame_time = m.frame_time;
  s.frames = m.frames;
  s.metres_per_unit = m.metres_per_unit;
  s.values.resize(static_cast<std::size_t>(m.frames) * 3);
  for (int f = 0; f < m.frames; ++f)
    for (int a = 0; a < 3; ++a) s.values[f * 3 + a] = path[f][a];
  return s;
}

}  // namespace ballistic::stimulus
