#include "motion.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace mocap {

double Motion::duration() const { return poses.size() < 2 ? 0.0 : static_cast<double>(poses.size() - 1) * frame_time; }

Pose samplePose(const Motion& motion, double t, bool loop) {
  if (motion.poses.empty()) throw std::invalid_argument("samplePose: motion '" + motion.name + "' has no poses");
  const double duration = motion.duration();
  if (motion.poses.size() == 1 || !(duration > 0.0) || !std::isfinite(t)) return motion.poses.front();
  if (loop) {
    t = std::fmod(t, duration);
    if (t < 0.0) t += duration;
  } else {
    t = std::clamp(t, 0.0, duration);
  }
  const double position = t / motion.frame_time;
  const std::size_t last = motion.poses.size() - 1;
  const std::size_t i = std::min(static_cast<std::size_t>(position), last);
  const std::size_t k = std::min(i + 1, last);
  const float a = static_cast<float>(position - static_cast<double>(i));
  if (i == k || a <= 0.0f) return motion.poses[i];

  const Pose& p = motion.poses[i];
  const Pose& q = motion.poses[k];
  Pose out;
  out.root = glm::mix(p.root, q.root, a);
  // glm::slerp takes the shorter way round, whatever the signs of the two quaternions.
  for (int j = 0; j < kNumJoints; ++j) out.rotations[j] = glm::normalize(glm::slerp(p.rotations[j], q.rotations[j], a));
  return out;
}

}  // namespace mocap
