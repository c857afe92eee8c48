// Poses of the 27-joint skeleton and forward kinematics.
//
// Frames. The body frame (and the world frame mocapsrc and the tree place bodies in) is
// right-handed, in millimetres, y up, the ground at y = 0; a body at rest stands at the origin
// facing +z, its left side towards +x. Every joint's rest frame is aligned with the body frame,
// so a pose is a rotation per joint relative to the rest pose.
#pragma once

#include <array>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include "skeleton.h"

namespace mocap {

/// Where the joints are in the rest pose (mm, body frame).
struct RestSkeleton {
  std::array<glm::vec3, kNumJoints> joints{};
};

/// A pose: where the root (Hips) is, and each joint's rotation relative to its rest pose,
/// expressed in its parent's frame (the root's in the world frame).
struct Pose {
  glm::vec3 root{0.0f};
  std::array<glm::quat, kNumJoints> rotations;

  Pose() { rotations.fill(glm::quat(1.0f, 0.0f, 0.0f, 0.0f)); }
  /// The rest pose with the root where the rest skeleton has it.
  static Pose rest(const RestSkeleton& skeleton);
};

/// Global transforms of the joints of a posed skeleton.
struct JointTransforms {
  std::array<glm::vec3, kNumJoints> positions{};  ///< mm, world frame
  std::array<glm::quat, kNumJoints> rotations;    ///< world_from_rest of each joint's frame
};

/// Forward kinematics: rotation[j] = rotation[parent]·local[j];
/// position[j] = position[parent] + rotation[parent]·(rest[j] − rest[parent]).
JointTransforms forwardKinematics(const RestSkeleton& skeleton, const Pose& pose);
/// The same for joint `j` > 0 alone, its parent's transform in `transforms` already: after a
/// change of the pose below some joint, that joint and the joints under it, parents first,
/// give what forwardKinematics would.
void forwardKinematicsJoint(const RestSkeleton& skeleton, const Pose& pose, int j, JointTransforms& transforms);

/// Linear-blend-skinning matrices: world_from_rest of each joint, T(position)·R(rotation)·T(−rest).
std::array<glm::mat4, kNumJoints> skinningMatrices(const RestSkeleton& skeleton,
                                                   const JointTransforms& transforms);
/// The same for joint `j` alone.
glm::mat4 skinningMatrix(const RestSkeleton& skeleton, const JointTransforms& transforms, int j);

}  // namespace mocap
