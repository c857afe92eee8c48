#include "evaluation.h"

#include <algorithm>
#include <cmath>

namespace mocap {

const std::vector<int>& evaluatedJoints() {
  static const std::vector<int> joints = [] {
    std::vector<int> j;
    for (int i = 0; i < kNumJoints; ++i) {
      const Joint joint = static_cast<Joint>(i);
      if (joint == Joint::LEFT_FINGER_BASE || joint == Joint::LEFT_HAND_FINGER1 ||
          joint == Joint::RIGHT_FINGER_BASE || joint == Joint::RIGHT_HAND_FINGER1 ||
          joint == Joint::LEFT_TOE_BASE || joint == Joint::RIGHT_TOE_BASE)
        continue;
      j.push_back(i);
    }
    return j;
  }();
  return joints;
}

FrameAccuracy frameAccuracy(const JointSet& estimate, const JointSet& truth, double pck_px) {
  FrameAccuracy a;
  const glm::vec3 root_e = estimate.camera[0], root_t = truth.camera[0];
  const double scale_e = 320.0 / estimate.width, scale_t = 320.0 / truth.width;
  int within = 0;
  for (int j : evaluatedJoints()) {
    const glm::vec2 pe = glm::vec2((estimate.image[j] + 0.5f) * static_cast<float>(scale_e) - 0.5f);
    const glm::vec2 pt = glm::vec2((truth.image[j] + 0.5f) * static_cast<float>(scale_t) - 0.5f);
    const double e2 = glm::length(pe - pt);
    a.joint_err2d_px[j] = e2;
    a.err2d_px += e2;
    within += e2 <= pck_px;
    const double e3 = glm::length((estimate.camera[j] - root_e) - (truth.camera[j] - root_t));
    a.joint_mpjpe_mm[j] = e3;
    a.mpjpe_mm += e3;
  }
  const double n = static_cast<double>(evaluatedJoints().size());
  a.err2d_px /= n;
  a.mpjpe_mm /= n;
  a.pck = within / n;
  return a;
}

AccuracyAccumulator::AccuracyAccumulator(const VerdictOptions& options) : options_(options) {}

void AccuracyAccumulator::add(const FrameAccuracy& frame) {
  ++frames_;
  ++estimated_;
  sum_err2d_ += frame.err2d_px;
  sum_mpjpe_ += frame.mpjpe_mm;
  sum_pck_ += frame.pck;
  max_err2d_ = std::max(max_err2d_, frame.err2d_px);
  diverged_ += frame.err2d_px > options_.diverged_px;
  for (int j : evaluatedJoints()) {
    sum_joint_[j] += frame.joint_err2d_px[j];
    sum_joint_3d_[j] += frame.joint_mpjpe_mm[j];
  }
}

void AccuracyAccumulator::addMissing(bool lost) {
  ++frames_;
  lost_ += lost;
}

double AccuracyAccumulator::err2dPx() const { return estimated_ ? sum_err2d_ / estimated_ : 0.0; }
double AccuracyAccumulator::mpjpeMm() const { return estimated_ ? sum_mpjpe_ / estimated_ : 0.0; }
double AccuracyAccumulator::pck() const { return estimated_ ? sum_pck_ / estimated_ : 0.0; }

std::array<double, kNumJoints> AccuracyAccumulator::jointErr2dPx() const {
  std::array<double, kNumJoints> out{};
  if (estimated_)
    for (int j : evaluatedJoints()) out[j] = sum_joint_[j] / estimated_;
  return out;
}

std::array<double, kNumJoints> AccuracyAccumulator::jointMpjpeMm() const {
  std::array<double, kNumJoints> out{};
  if (estimated_)
    for (int j : evaluatedJoints()) out[j] = sum_joint_3d_[j] / estimated_;
  return out;
}

std::string AccuracyAccumulator::verdict() const {
  if (estimated_ == 0) return "fail";
  const double bad = static_cast<double>(lost_ + diverged_) / std::max(1u, frames_);
  if (bad > options_.fail_fraction) return "fail";
  return err2dPx() > options_.success_px ? "error" : "success";
}

}  // namespace mocap
