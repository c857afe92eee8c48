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

static Suite* pose_suite(void) {
  Suite* s = suite_create("pose");
  TCase* tc = tcase_create("kinematics");
  tcase_add_test(tc, test_rest_pose_reproduces_rest_skeleton);
  tcase_add_test(tc, test_rotations_compose_down_the_chain);
  suite_add_tcase(s, tc);
  return s;
}

MOCAP_CHECK_MAIN(pose_suite)
