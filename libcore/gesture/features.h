// What the move recogniser looks at in one pose: body-centric, size-free measurements of the
// arms, the hips and the heading, computed from the 3D joints in the camera frame of the pose
// meta (mm; x right, y down, z forward).
//
// Units. Every length is divided by one of the person's own dimensions, measured from the pose
// stream itself (BodyDimensions): hand positions by the arm's length (shoulder joint → elbow →
// wrist), hip heights and displacements by the leg's (hip → knee → ankle), hand-to-chest distances
// by the trunk's (Hips → LowerBack → Spine → Spine1 → Neck). These are sums of bone lengths, which
// no pose changes, so they are the same in every frame of a tracked body; a child and a tall man
// give the same numbers for the same move.
//
// Axes. "Up" is a direction of the camera frame (GestureOptions::up; the camera's −y by default,
// right for the paper's level camera and within cos 15° ≈ 0.97 for one tilted by 15°). The
// person's own left is the horizontal part of their right → left hip and shoulder lines, so it
// turns with them: a person facing the camera has their left towards +x, the *right* of the
// image.
#pragma once

#include <array>

#include <glm/glm.hpp>

#include "body/skeleton.h"

namespace mocap {

/// @brief The person's own dimensions (mm), from the poses seen so far.
struct BodyDimensions {
  float arm[2] = {0.0f, 0.0f};  ///< shoulder joint → elbow → wrist, [0] left, [1] right
  float leg = 0.0f;             ///< hip → knee → ankle, mean of both legs
  float trunk = 0.0f;           ///< Hips → LowerBack → Spine → Spine1 → Neck
  int frames = 0;               ///< poses they were averaged over

  /// @brief Every dimension positive.
  bool valid() const;
};

/// @brief The bone-length sums of one pose (frames = 1).
BodyDimensions measureBody(const std::array<glm::vec3, kNumJoints>& joints);

/// @brief Folds `pose` into the running means of `dims`. After `max_frames` poses the means
/// become exponential averages over about that many, so slow drifts of an estimate are followed.
void accumulateBody(BodyDimensions& dims, const BodyDimensions& pose, int max_frames = 100);

/// @brief One arm, relative to its shoulder joint (LeftArm / RightArm), in arm lengths.
struct ArmFeatures {
  float height = 0.0f;   ///< of the wrist above the shoulder: −1 hanging, 0 level, +1 straight up
  float lateral = 0.0f;  ///< out to the arm's own side (left for the left arm); 1: straight out
  float forward = 0.0f;  ///< in front of the chest
  float chest = 0.0f;    ///< wrist to the chest point (see PoseFeatures::chest), in trunk lengths
};

/// @brief Everything the recogniser reads from one pose.
struct PoseFeatures {
  std::array<ArmFeatures, 2> arms;  ///< [0] left, [1] right (the person's own)
  /// Height of the Hips joint above the lower ankle, in leg lengths: about 1 standing, 0.5–0.7
  /// in a crouch. Independent of where the floor is.
  float hip_height = 0.0f;
  /// Height of the Hips along "up" (leg lengths, from the camera centre's level): compared with
  /// its own earlier values, it says whether the hips went down (a crouch) or the feet came up (a
  /// tucked jump).
  float hips_level = 0.0f;
  /// The Hips' horizontal position (leg lengths) in a fixed horizontal basis of the camera frame
  /// ("up" × camera x, and camera x made horizontal).
  glm::vec2 hips_ground{0.0f};
  /// The person's own left, horizontal, in the same basis (unit), from the hip line.
  glm::vec2 left_ground{1.0f, 0.0f};
  /// The ankles' horizontal positions (leg lengths, same basis), [0] left, [1] right: where the
  /// person stands while both feet are down.
  std::array<glm::vec2, 2> ankles_ground{};
  /// How much higher one ankle is than the other (leg lengths): about 0 with both feet on the
  /// floor.
  float feet_height_difference = 0.0f;
  /// The point on the chest where "hands on the chest" are measured from, mm, camera frame:
  /// between Spine1 and Neck, a quarter of a trunk length in front of the spine.
  glm::vec3 chest{0.0f};
};

/// @brief The features of one pose (joints in the camera frame, mm) for a body of dimensions
/// `dims` (valid()), with `up` the unit up direction in the camera frame.
PoseFeatures poseFeatures(const std::array<glm::vec3, kNumJoints>& joints, const BodyDimensions& dims,
                          const glm::vec3& up);

}  // namespace mocap
