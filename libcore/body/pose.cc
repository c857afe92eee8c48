#include "pose.h"

#include <glm/gtc/matrix_transform.hpp>

namespace mocap {

Pose Pose::rest(const RestSkeleton& skeleton) {
  Pose pose;
  pose.root = skeleton.joints[0];
  return pose;
}

JointTransforms forwardKinematics(const RestSkeleton& skeleton, const Pose& pose) {
  JointTransforms out;
  out.positions[0] = pose.root;
  out.rotations[0] = pose.rotations[0];
  for (int j = 1; j < kNumJoints; ++j) forwardKinematicsJoint(skeleton, pose, j, out);
  return out;
}

void forwardKinematicsJoint(const RestSkeleton& skeleton, const Pose& pose, int j, JointTransforms& out) {
  const int p = kJointParents[j];
  out.rotations[j] = out.rotations[p] * pose.rotations[j];
  out.positions[j] = out.positions[p] + out.rotations[p] * (skeleton.joints[j] - skeleton.joints[p]);
}

std::array<glm::mat4, kNumJoints> skinningMatrices(const RestSkeleton& skeleton,
                                                   const JointTransforms& transforms) {
  std::array<glm::mat4, kNumJoints> out;
  for (int j = 0; j < kNumJoints; ++j) out[j] = skinningMatrix(skeleton, transforms, j);
  return out;
}

glm::mat4 skinningMatrix(const RestSkeleton& skeleton, const JointTransforms& transforms, int j) {
  const glm::mat4 rotate = glm::mat4_cast(transforms.rotations[j]);
  return glm::translate(glm::mat4(1.0f), transforms.positions[j]) * rotate *
         glm::translate(glm::mat4(1.0f), -skeleton.joints[j]);
}

}  // namespace mocap
