#include "body/pose.h"

#include <glm/gtc/quaternion.hpp>

#include "check_main.h"

using namespace mocap;

namespace {

RestSkeleton straightSkeleton() {
  // Every joint 100 mm above its parent: a vertical chain per branch.
  RestSkeleton s;
  s.joints[0] = glm::vec3(0, 1000, 0);
  for (int j = 1; j < kNumJoints; ++j) s.joints[j] = s.joints[kJointParents[j]] + glm::vec3(0, 100, 0);
  return s;
}

bool near(const glm::vec3& a, const glm::vec3& b, float tol = 1e-3f) { return glm::length(a - b) < tol; }

}  // namespace

START_TEST(test_rest_pose_reproduces_rest_skeleton) {
  const RestSkeleton s = straightSkeleton();
  const JointTransforms t = forwardKinematics(s, Pose::rest(s));
  for (int j = 0; j < kNumJoints; ++j) ck_assert(near(t.positions[j], s.joints[j]));
  const auto m = skinningMatrices(s, t);
  for (int j = 0; j < kNumJoints; ++j) ck_assert(near(glm::vec3(m[j] * glm::vec4(5, 7, 9, 1)), glm::vec3(5, 7, 9)));
}
END_TEST

START_TEST(test_rotations_compose_down_the_chain) {
  const RestSkeleton s = straightSkeleton();
  Pose pose = Pose::rest(s);
  const int arm = index(Joint::LEFT_ARM), fore = index(Joint::LEFT_FORE_ARM), hand = index(Joint::LEFT_HAND);
  // Rotating the upper arm 90° about z swings the forearm and hand with it.
  pose.rotations[arm] = glm::angleAxis(glm::radians(90.0f), glm::vec3(0, 0, 1));
  const JointTransforms t = forwardKinematics(s, pose);
  ck_assert(near(t.positions[arm], s.joints[arm]));
  ck_assert(near(t.positions[fore], s.joints[arm] + glm::vec3(-100, 0, 0)));
  ck_assert(near(t.positions[hand], s.joints[arm] + glm::vec3(-200, 0, 0)));
  // A vertex at the hand, skinned to the forearm, follows.
  const auto m = skinningMatrices(s, t);
  ck_assert(near(glm::vec3(m[fore] * glm::vec4(s.joints[hand], 1)), t.positions[hand]));
  // Moving the root moves everything.
  pose.root += glm::vec3(10, 0, -20);
  const JointTransforms moved = forwardKinematics(s, pose);
  ck_assert(near(moved.positions[hand], t.positions[hand] + glm::vec3(10, 0, -20)));
}
END_TEST

// After a change below the left shoulder, that joint and those under it made again, parents
// first (forwardKinematicsJoint, skinningMatrix), are what the whole chain gives, to the bit.
START_TEST(test_part_of_the_chain_made_again) {
  const RestSkeleton s = straightSkeleton();
  Pose pose = Pose::rest(s);
  pose.rotations[index(Joint::SPINE)] = glm::angleAxis(0.3f, glm::normalize(glm::vec3(1, 2, 0)));
  JointTransforms part = forwardKinematics(s, pose);
  std::array<glm::mat4, kNumJoints> matrices = skinningMatrices(s, part);
  pose.rotations[index(Joint::LEFT_ARM)] = glm::angleAxis(0.7f, glm::normalize(glm::vec3(0, 1, 1)));
  pose.rotations[index(Joint::LEFT_FORE_ARM)] = glm::angleAxis(-0.4f, glm::vec3(1, 0, 0));
  for (const Joint j : {Joint::LEFT_ARM, Joint::LEFT_FORE_ARM, Joint::LEFT_HAND, Joint::LEFT_FINGER_BASE,
                        Joint::LEFT_HAND_FINGER1}) {
    forwardKinematicsJoint(s, pose, index(j), part);
    matrices[index(j)] = skinningMatrix(s, part, index(j));
  }
  const JointTransforms whole = forwardKinematics(s, pose);
  const std::array<glm::mat4, kNumJoints> whole_matrices = skinningMatrices(s, whole);
  for (int j = 0; j < kNumJoints; ++j) {
    ck_assert(part.positions[j] == whole.positions[j]);
    ck_assert(part.rotations[j] == whole.rotations[j]);
    ck_assert(matrices[j] == whole_matrices[j]);
  }
  ck_assert(!near(whole.positions[index(Joint::LEFT_HAND)], forwardKinematics(s, Pose::rest(s)).positions[index(Joint::LEFT_HAND)]));
}
END_TEST

static Suite* pose_suite(void) {
  Suite* s = suite_create("pose");
  TCase* tc = tcase_create("kinematics");
  tcase_add_test(tc, test_rest_pose_reproduces_rest_skeleton);
  tcase_add_test(tc, test_rotations_compose_down_the_chain);
  tcase_add_test(tc, test_part_of_the_chain_made_again);
  suite_add_tcase(s, tc);
  return s;
}

MOCAP_CHECK_MAIN(pose_suite)
