// The dynamic model of the tracker (DESIGN.md §1.5): a first-order model in joint-angle space,
// p(x_t | x_t-1) = N(x_t-1, Λ), Λ = diag(σ_j²) with σ_j per body part from motion data (eq. 8),
// and, for DM2, σ'_j = m·σ_j for the parts the current estimate hides (eq. 9).
#pragma once

#include <array>
#include <vector>

#include "body/pose.h"
#include "body/skeleton.h"
#include "mocap/motion.h"

namespace mocap {

/// @brief σ_j of eq. 8 as angular speeds (rad/s) per body part; times the frame interval, they
/// are the standard deviation of a joint's rotation from one frame to the next.
struct TransitionModel {
  std::array<float, kNumBodyParts> speed{};

  /// @brief The RMS angular speed of each part's joints over `motions`, sampled at `rate` Hz.
  static TransitionModel learn(const std::vector<Motion>& motions, double rate = 30.0);
  /// @brief What learn() gives for the 16 bundled CMU clips at 30 Hz (transition_test checks it).
  static TransitionModel defaults();
};

/// DM1: eq. 8 alone. DM2: eq. 8 with the σ of hidden parts raised by the occlusion factor (eq. 9).
enum class Dynamics { kDm1, kDm2 };

/// @brief σ'_j of eq. 9 for one frame interval `dt`: speed·dt, times `occlusion_factor` (m)
/// for the parts `hidden` says the current estimate hides when the dynamics are DM2.
std::array<double, kNumBodyParts> frameSigmas(const TransitionModel& model, double dt,
                                              Dynamics dynamics,
                                              const std::array<bool, kNumBodyParts>& hidden,
                                              double occlusion_factor);

/// @brief The squared Mahalanobis distance of eq. 8 between two poses, split by body part: for
/// each part p, Σ θ_j² / σ_j² over its joints in transitionJoints() but the root, with θ_j the
/// angle between the joints' local rotations and 1/σ_j² = inv_sigma2[j]; the root's (its whole
/// rotation: turning is a rotation of the root) is returned apart, in `root`. Their sum is eq. 8's
/// exponent ×2. Uses θ² ≈ 8·(1 − |q·q'|), within 2% up to 90°.
std::array<float, kNumBodyParts> partDistances2(const Pose& a, const Pose& b,
                                                const std::array<float, kNumJoints>& inv_sigma2,
                                                float& root);

/// Whether eq. 8 compares joint j: fingers and toes, which barely change a silhouette, are left
/// out, and so is Neck1 (the neck moves as one).
constexpr bool isTransitionJoint(int j) {
  const Joint joint = static_cast<Joint>(j);
  return !(joint == Joint::LEFT_FINGER_BASE || joint == Joint::LEFT_HAND_FINGER1 ||
           joint == Joint::RIGHT_FINGER_BASE || joint == Joint::RIGHT_HAND_FINGER1 ||
           joint == Joint::LEFT_TOE_BASE || joint == Joint::RIGHT_TOE_BASE || joint == Joint::NECK1);
}

/// The joints eq. 8 compares, in increasing order (the root first).
const std::vector<int>& transitionJoints();

}  // namespace mocap
