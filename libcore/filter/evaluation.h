// Accuracy of an estimated pose against the truth, frame by frame and over a clip, with the
// paper's three outcomes (Figure 4): fail, error (inaccurate), success.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "body/skeleton.h"

namespace mocap {

/// The joints accuracy is measured on: all but the finger and toe joints, which the silhouette
/// barely constrains.
const std::vector<int>& evaluatedJoints();

/// One frame's joints, as the pose meta has them.
struct JointSet {
  std::array<glm::vec3, kNumJoints> camera{};  ///< mm, camera frame
  std::array<glm::vec2, kNumJoints> image{};   ///< pixels of a frame `width` wide
  float width = 320.0f;                        ///< the frame width the image points refer to
};

struct FrameAccuracy {
  double err2d_px = 0.0;   ///< mean 2D error, in pixels of a 320-pixel-wide frame
  double mpjpe_mm = 0.0;   ///< mean 3D error after aligning the roots
  double pck = 0.0;        ///< fraction of joints within `pck_px` (at 320 px wide)
  std::array<double, kNumJoints> joint_err2d_px{};
  std::array<double, kNumJoints> joint_mpjpe_mm{};  ///< each joint's 3D error, the roots aligned
};

/// @brief Errors of `estimate` against `truth` (see FrameAccuracy).
FrameAccuracy frameAccuracy(const JointSet& estimate, const JointSet& truth, double pck_px = 10.0);

/// The thresholds of the verdict (docs/elements/poseeval.md).
struct VerdictOptions {
  double success_px = 5.0;    ///< a clip whose mean 2D error is at most this is a success
  double diverged_px = 20.0;  ///< a frame with a larger 2D error has lost the person
  double fail_fraction = 0.1; ///< fail when more than this share of frames diverged or were lost
  double pck_px = 10.0;       ///< PCK's radius
};

/// @brief Accumulates frames into a clip's accuracy and verdict.
class AccuracyAccumulator {
 public:
  explicit AccuracyAccumulator(const VerdictOptions& options = {});
  /// A frame the tracker estimated.
  void add(const FrameAccuracy& frame);
  /// A frame with a truth but no estimate (lost, or still initialising).
  void addMissing(bool lost);

  unsigned frames() const { return frames_; }      ///< frames with a truth
  unsigned estimated() const { return estimated_; }
  unsigned lost() const { return lost_; }
  unsigned diverged() const { return diverged_; }
  double err2dPx() const;
  double mpjpeMm() const;
  double pck() const;
  double maxErr2dPx() const { return max_err2d_; }
  std::array<double, kNumJoints> jointErr2dPx() const;
  /// Each evaluated joint's mean 3D error after aligning the roots (their mean is mpjpeMm()).
  std::array<double, kNumJoints> jointMpjpeMm() const;
  /// "fail": lost or diverged in more than fail_fraction of the frames (or never estimated);
  /// "error": tracked, but the mean 2D error is above success_px; "success" otherwise.
  std::string verdict() const;

 private:
  VerdictOptions options_;
  unsigned frames_ = 0, estimated_ = 0, lost_ = 0, diverged_ = 0;
  double sum_err2d_ = 0, sum_mpjpe_ = 0, sum_pck_ = 0, max_err2d_ = 0;
  std::array<double, kNumJoints> sum_joint_{}, sum_joint_3d_{};
};

}  // namespace mocap
