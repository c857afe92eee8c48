// The pose database of the tree (DESIGN.md §1.3): poses from the bundled motion-capture clips,
// retargeted to our skeleton, near-duplicates dropped by the paper's rule, and augmented with
// turns about the vertical all the way round, left/right mirrors, and systematic sweeps for the
// moves of the game (§1.8). docs/tree.md explains the choices and gives the counts.
//
// Canonical frame (the tree's; see tree.h): the root's horizontal position is removed (Hips at
// x = z = 0) and its height kept; the root's whole orientation is kept, including the turn
// about the vertical ("heading"). A database pose is a *configuration* — everything but the
// heading — at a heading: the configurations are deduplicated, the headings spread over them.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/gtc/quaternion.hpp>

#include "body/pose.h"

namespace mocap {

/// @brief A pose without its heading: the root's height, the root's rotation with its twist
/// about the vertical removed (the swing of a swing–twist decomposition about y), and every
/// other joint's rotation as in Pose.
struct PoseConfig {
  float height = 0.0f;  ///< mm, the root's y
  std::array<glm::quat, kNumJoints> rotations;

  PoseConfig() { rotations.fill(glm::quat(1.0f, 0.0f, 0.0f, 0.0f)); }
};

/// @brief The heading of a root rotation: the angle of its twist about the vertical (radians,
/// counter-clockwise seen from above; a body at rest faces +z at heading 0).
float headingOf(const glm::quat& root_rotation);

/// @brief Splits a pose into its configuration and heading (root x, z dropped).
PoseConfig toConfig(const Pose& pose, float* heading = nullptr);

/// @brief The pose of a configuration turned to `heading` about the vertical, root at x = z = 0.
Pose toPose(const PoseConfig& config, float heading);

/// @brief The joint that mirrors each joint (left ↔ right; the spine, neck and head map to
/// themselves). Our skeleton table lists each left joint 6 (arms) or 4 (legs) before its right one.
int mirrorJoint(int joint);
/// @brief The body part that mirrors each part.
BodyPart mirrorPart(BodyPart part);

/// @brief The mirror image of a rotation in the plane x = 0 (the body's left–right plane).
inline glm::quat mirrorRotation(const glm::quat& q) { return glm::quat(q.w, q.x, -q.y, -q.z); }

/// @brief The mirror image of a pose in the plane x = 0: left and right swapped, x negated.
/// Seen by a camera on the z axis (Camera::standard), its silhouette is the original's flipped
/// left to right — for a symmetric body, which ours is to within 0.1 px a silhouette.
Pose mirrorPose(const Pose& pose);
PoseConfig mirrorConfig(const PoseConfig& config);

/// @brief The joints whose rotations the paper's duplicate rule compares: all but the fingers
/// and toes (leaf bones of a few centimetres that barely change a silhouette).
const std::vector<int>& dedupJoints();

/// @brief The largest angle (radians) between two configurations' rotations over dedupJoints().
float maxJointAngle(const PoseConfig& a, const PoseConfig& b);

/// @brief The bundled CMU clips (models/motions/cmu), by name (the file name without ".bvh").
std::vector<std::string> bundledMotionNames();
/// @brief The clips kept out of the default tree so that the tracker can be evaluated on
/// motions the tree has not seen (docs/tree.md): 01_01 (hops, turns round), cmuGolf (the golf
/// swing), 12_03 (a walk), 13_42 (a jump).
std::vector<std::string> heldOutMotionNames();
/// @brief The BVH file of a bundled clip.
std::string bundledMotionPath(const std::string& name);

/// @brief How the database is made.
struct PoseDatabaseOptions {
  /// BVH files to take poses from; empty: the bundled clips but the held-out ones.
  std::vector<std::string> motions;
  /// The number of poses wanted. Configurations are spread over headings to reach it; with
  /// `mirror` it is rounded up to an even number. Fewer than there are configurations: a random
  /// subset of the configurations, each at one heading.
  int poses = 57000;
  /// The paper's duplicate rule: a pose is kept only if some joint angle differs from every
  /// kept pose by more than this (degrees), or the root's height by more than dedup_height_mm.
  float dedup_angle_deg = 10.0f;
  float dedup_height_mm = 50.0f;
  /// Add the mirror image of every pose (left ↔ right).
  bool mirror = true;
  /// Add the systematic sweeps of the game's moves (arm raises and swings, pointing, the
  /// transfigure pose, crouches, sideways steps) to the clips' poses.
  bool sweeps = true;
  std::uint32_t seed = 1;  ///< for the headings (the build is deterministic)

  /// @brief Valid values; on failure `why` says what is wrong.
  bool Check(std::string* why = nullptr) const;
};

/// @brief The database: configurations, and poses as (configuration, heading) pairs.
///
/// When mirrored, `poses` holds one pose of each mirror pair and the database is `poses`
/// followed by their mirror images (mirrorPose of each, in the same order): the tree stores the
/// first half and flips it for the second (tree.h).
struct PoseDatabase {
  struct Entry {
    std::uint32_t config = 0;
    float heading = 0.0f;  ///< radians in [0, 2π)
  };
  /// Where a configuration came from.
  enum class Source : std::uint8_t { kClip, kSweep };

  std::vector<PoseConfig> configs;
  std::vector<Source> config_sources;
  std::vector<Entry> poses;
  bool mirrored = false;
  std::vector<std::string> motions;  ///< names of the clips used, in order

  // What went in (for `mocap-tree info` and docs/tree.md).
  std::size_t clip_frames = 0;       ///< frames read from the clips
  std::size_t sweep_candidates = 0;  ///< sweep poses generated
  std::size_t clip_configs = 0;      ///< configurations kept from the clips
  std::size_t sweep_configs = 0;     ///< ... and from the sweeps

  /// @brief The number of poses, mirror images included.
  std::size_t size() const { return poses.size() * (mirrored ? 2 : 1); }
  /// @brief Pose i of the stored half.
  Pose pose(std::size_t i) const { return toPose(configs[poses[i].config], poses[i].heading); }
};

/// @brief Builds the database for a body's rest skeleton. Throws MotionError (mocap/bvh.h) on a
/// bad BVH file, std::invalid_argument on bad options.
PoseDatabase buildPoseDatabase(const RestSkeleton& skeleton, const PoseDatabaseOptions& options);

/// @brief The sweep poses alone (configurations on a neutral stance; docs/tree.md lists them).
std::vector<PoseConfig> sweepConfigs(const RestSkeleton& skeleton);

}  // namespace mocap
