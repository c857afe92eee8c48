#include "dynamics.h"

#include <algorithm>
#include <cmath>

namespace mocap {

TransitionModel TransitionModel::learn(const std::vector<Motion>& motions, double rate) {
  std::array<double, kNumBodyParts> sum2{};
  std::array<long, kNumBodyParts> count{};
  const double dt = 1.0 / rate;
  for (const Motion& m : motions) {
    if (m.poses.size() < 2) continue;
    Pose previous = samplePose(m, 0.0);
    for (double t = dt; t <= m.duration(); t += dt) {
      const Pose pose = samplePose(m, t);
      for (int j = 0; j < kNumJoints; ++j) {
        const float d = std::min(1.0f, std::fabs(glm::dot(previous.rotations[j], pose.rotations[j])));
        const double speed = 2.0 * std::acos(d) / dt;
        const int p = index(kJointParts[j]);
        sum2[p] += speed * speed;
        ++count[p];
      }
      previous = pose;
    }
  }
  TransitionModel model;
  for (int p = 0; p < kNumBodyParts; ++p)
    model.speed[p] = count[p] ? static_cast<float>(std::sqrt(sum2[p] / count[p])) : 1.0f;
  return model;
}

TransitionModel TransitionModel::defaults() {
  // learn() over models/motions/cmu/*.bvh at 30 Hz, retargeted onto body A5 (rad/s), in the order
  // of MOCAP_BODY_PARTS: head, torso, left upper/lower arm, hand, right upper/lower arm, hand,
  // left thigh/shin/foot, right thigh/shin/foot.
  return TransitionModel{{0.88f, 0.71f, 2.54f, 1.71f, 1.15f, 2.93f, 2.08f, 2.77f, 2.01f, 2.20f,
                          2.74f, 2.15f, 2.62f, 2.80f}};
}

std::array<double, kNumBodyParts> frameSigmas(const TransitionModel& model, double dt,
                                              Dynamics dynamics,
                                              const std::array<bool, kNumBodyParts>& hidden,
                                              double occlusion_factor) {
  std::array<double, kNumBodyParts> sigma;
  for (int p = 0; p < kNumBodyParts; ++p) {
    sigma[p] = model.speed[p] * dt;
    if (dynamics == Dynamics::kDm2 && hidden[p]) sigma[p] *= occlusion_factor;  // eq. 9
  }
  return sigma;
}

const std::vector<int>& transitionJoints() {
  static const std::vector<int> joints = [] {
    std::vector<int> j;
    for (int i = 0; i < kNumJoints; ++i)
      if (isTransitionJoint(i)) j.push_back(i);
    return j;
  }();
  return joints;
}

std::array<float, kNumBodyParts> partDistances2(const Pose& a, const Pose& b,
                                                const std::array<float, kNumJoints>& inv_sigma2,
                                                float& root) {
  std::array<float, kNumBodyParts> parts{};
  root = 0.0f;
  for (int j : transitionJoints()) {
    const float d = std::fabs(glm::dot(a.rotations[j], b.rotations[j]));
    const float theta2 = 8.0f * (1.0f - std::min(d, 1.0f)) * inv_sigma2[j];
    if (j == 0)
      root = theta2;
    else
      parts[index(kJointParts[j])] += theta2;
  }
  return parts;
}

}  // namespace mocap
