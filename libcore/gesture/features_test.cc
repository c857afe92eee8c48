#include "gesture/features.h"

#include <cmath>
#include <map>
#include <string>

#include <glm/gtc/quaternion.hpp>

#include "body/body_model.h"
#include "gesture/move_clips.h"
#include "gesture/test_clips.h"
#include "mocap/retarget.h"

#include "check_main.h"  // last: Check's macros clash with the standard headers

using namespace mocap;

namespace {

const BodyModel& body(const std::string& name = kDefaultBodyName) {
  static const BodyModelLoader loader;
  static std::map<std::string, BodyModel> bodies;
  auto it = bodies.find(name);
  if (it == bodies.end()) it = bodies.emplace(name, loader.load(name)).first;
  return it->second;
}

const glm::vec3 kUp(0.0f, -1.0f, 0.0f);

std::array<glm::vec3, kNumJoints> cameraJoints(const RestSkeleton& skeleton, const Pose& pose,
                                               const Camera& camera = Camera::standard()) {
  const JointTransforms world = forwardKinematics(skeleton, pose);
  std::array<glm::vec3, kNumJoints> joints;
  for (int j = 0; j < kNumJoints; ++j) joints[j] = camera.toCamera(world.positions[j]);
  return joints;
}

// A key pose held: its first frame (the idle sway barely moves it).
Pose held(const KeyPose& key) { return animate(body().skeleton, {{0.0, key}, {0.1, key}}, 10.0).front(); }

PoseFeatures featuresOf(const KeyPose& key) {
  const auto joints = cameraJoints(body().skeleton, held(key));
  return poseFeatures(joints, measureBody(joints), kUp);
}

}  // namespace

// The dimensions are sums of bone lengths: the same in every pose, and in proportion to the body.
START_TEST(test_dimensions_are_bone_lengths) {
  const RestSkeleton& rest = body().skeleton;
  const BodyDimensions at_rest = measureBody(rest.joints);
  ck_assert(at_rest.valid());
  auto bone = [&](Joint a, Joint b) { return glm::length(rest.joints[index(a)] - rest.joints[index(b)]); };
  ck_assert_float_eq_tol(
      at_rest.arm[0],
      bone(Joint::LEFT_ARM, Joint::LEFT_FORE_ARM) + bone(Joint::LEFT_FORE_ARM, Joint::LEFT_HAND), 1e-3f);
  ck_assert_float_eq_tol(at_rest.arm[0], at_rest.arm[1], 1e-2f);
  ck_assert_msg(at_rest.leg > 780.0f && at_rest.leg < 880.0f, "A5's leg %.0f mm", at_rest.leg);
  ck_assert_msg(at_rest.trunk > 500.0f && at_rest.trunk < 620.0f, "A5's trunk %.0f mm", at_rest.trunk);

  const Motion jacks = loadMotion(dataPath("motions/cmu/13_29.bvh"), rest);
  BodyDimensions running;
  for (size_t f = 0; f < jacks.poses.size(); f += 40) {
    const BodyDimensions d = measureBody(cameraJoints(rest, jacks.poses[f]));
    ck_assert_float_eq_tol(d.arm[1], at_rest.arm[1], 0.05f);
    ck_assert_float_eq_tol(d.leg, at_rest.leg, 0.05f);
    ck_assert_float_eq_tol(d.trunk, at_rest.trunk, 0.05f);
    accumulateBody(running, d);
  }
  ck_assert_float_eq_tol(running.leg, at_rest.leg, 0.05f);

  // A 110 cm boy's legs are far shorter than a 180 cm man's, but in proportion.
  const BodyDimensions boy = measureBody(body("boy110").skeleton.joints);
  const BodyDimensions man = measureBody(body("A7").skeleton.joints);
  ck_assert_msg(boy.leg < 0.7f * man.leg, "boy %.0f, man %.0f", boy.leg, man.leg);
  ck_assert_msg(std::abs(boy.trunk / boy.leg - man.trunk / man.leg) < 0.15f, "trunk/leg %.2f vs %.2f",
                boy.trunk / boy.leg, man.trunk / man.leg);

  // Invalid poses leave the running means alone.
  BodyDimensions bad;
  const BodyDimensions before = running;
  accumulateBody(running, bad);
  ck_assert_float_eq(running.leg, before.leg);
}
END_TEST

START_TEST(test_standing_at_ease) {
  const PoseFeatures f = featuresOf(KeyPose());
  for (const ArmFeatures& arm : f.arms) {
    ck_assert_msg(arm.height < -0.85f, "hanging arm at %.2f", arm.height);
    ck_assert_msg(arm.chest > 0.6f, "hand %.2f from the chest", arm.chest);
  }
  ck_assert_msg(f.hip_height > 0.9f && f.hip_height < 1.02f, "hips at %.2f", f.hip_height);
  ck_assert_float_eq_tol(f.feet_height_difference, 0.0f, 0.01f);
  // Facing the camera, the person's own left is the camera's +x: the right of the image.
  ck_assert_float_eq_tol(f.left_ground.x, 1.0f, 0.01f);
  ck_assert_float_eq_tol(f.left_ground.y, 0.0f, 0.1f);
  ck_assert_msg(f.ankles_ground[0].x > f.ankles_ground[1].x,
                "left ankle left of the right one, seen from the person");
  // 3.5 m from the camera: 4.2 leg lengths of A5.
  ck_assert_float_eq_tol(f.hips_ground.y, 3500.0f / measureBody(body().skeleton.joints).leg, 0.1f);
}
END_TEST

START_TEST(test_arm_features) {
  ArmKey out;
  out.direction = {1.0f, 0.0f, 0.0f};
  out.reach = 0.99f;
  out.elbow = {0.0f, -0.4f, -1.0f};
  KeyPose spread;
  spread.arms[0] = spread.arms[1] = out;
  PoseFeatures f = featuresOf(spread);
  for (const ArmFeatures& arm : f.arms) {
    ck_assert_msg(arm.lateral > 0.95f, "spread arm reaches %.2f out", arm.lateral);
    ck_assert_msg(std::abs(arm.height) < 0.1f, "spread arm at height %.2f", arm.height);
  }

  KeyPose up;
  up.arms[0].direction = up.arms[1].direction = {0.1f, 1.0f, 0.0f};
  up.arms[0].reach = up.arms[1].reach = 0.99f;
  f = featuresOf(up);
  for (const ArmFeatures& arm : f.arms) ck_assert_msg(arm.height > 0.9f, "raised arm at %.2f", arm.height);

  // Only the right arm up: the features keep the person's sides apart.
  KeyPose right_up;
  right_up.arms[1] = up.arms[1];
  f = featuresOf(right_up);
  ck_assert(f.arms[1].height > 0.9f && f.arms[0].height < -0.85f);

  KeyPose chest;
  chest.arms[0].direction = chest.arms[1].direction = {-0.66f, -0.33f, 0.68f};
  chest.arms[0].reach = chest.arms[1].reach = 0.36f;
  chest.arms[0].elbow = chest.arms[1].elbow = {1.0f, -0.55f, 0.0f};
  f = featuresOf(chest);
  for (const ArmFeatures& arm : f.arms)
    ck_assert_msg(arm.chest < 0.25f, "hand %.2f from the chest", arm.chest);
}
END_TEST

// The same motion on a child and on a tall man gives the same features.
START_TEST(test_features_are_size_free) {
  const std::string clip = dataPath("motions/moves/all-moves.bvh");
  const Motion reference_motion = loadMotion(clip, body().skeleton);
  const auto reference = test::poseStream(reference_motion, body().skeleton, 10.0);
  for (const char* name : {"boy110", "A7"}) {
    const Motion motion = loadMotion(clip, body(name).skeleton);
    const auto stream = test::poseStream(motion, body(name).skeleton, 10.0);
    ck_assert_int_eq(stream.size(), reference.size());
    const BodyDimensions dims = measureBody(stream.front().joints),
                         ref_dims = measureBody(reference.front().joints);
    const PoseFeatures first = poseFeatures(stream.front().joints, dims, kUp);
    const PoseFeatures ref_first = poseFeatures(reference.front().joints, ref_dims, kUp);
    float worst_arm = 0.0f, worst_hips = 0.0f, worst_step = 0.0f;
    for (size_t i = 0; i < stream.size(); ++i) {
      const PoseFeatures f = poseFeatures(stream[i].joints, dims, kUp);
      const PoseFeatures r = poseFeatures(reference[i].joints, ref_dims, kUp);
      for (int side = 0; side < 2; ++side) {
        worst_arm = std::max(worst_arm, std::abs(f.arms[side].height - r.arms[side].height));
        worst_arm = std::max(worst_arm, std::abs(f.arms[side].lateral - r.arms[side].lateral));
      }
      worst_hips = std::max(worst_hips, std::abs(f.hip_height - r.hip_height));
      // Steps measured from where the person started (the camera is as far from each).
      worst_step = std::max(worst_step, std::abs((f.hips_ground.x - first.hips_ground.x) -
                                                 (r.hips_ground.x - ref_first.hips_ground.x)));
    }
    ck_assert_msg(worst_arm < 0.06f, "%s: arm features differ by %.3f", name, worst_arm);
    ck_assert_msg(worst_hips < 0.06f, "%s: hip heights differ by %.3f", name, worst_hips);
    ck_assert_msg(worst_step < 0.03f, "%s: steps differ by %.3f leg lengths", name, worst_step);
  }
}
END_TEST

// A tilted camera: with "up" as the camera's −y the features change little; with the true up,
// not at all.
START_TEST(test_up_direction) {
  Camera tilted = Camera::standard();
  tilted.placement.tilt = 15.0f;
  const Pose pose = held(KeyPose());
  const auto level_joints = cameraJoints(body().skeleton, pose);
  const auto tilted_joints = cameraJoints(body().skeleton, pose, tilted);
  const BodyDimensions dims = measureBody(level_joints);
  const PoseFeatures level = poseFeatures(level_joints, dims, kUp);
  const PoseFeatures assumed = poseFeatures(tilted_joints, dims, kUp);
  ck_assert_msg(std::abs(assumed.hip_height - level.hip_height) < 0.05f, "%.3f vs %.3f", assumed.hip_height,
                level.hip_height);
  const glm::vec3 true_up = glm::mat3(tilted.camFromWorld()) * glm::vec3(0, 1, 0);
  const glm::vec3 level_up = glm::mat3(Camera::standard().camFromWorld()) * glm::vec3(0, 1, 0);
  const PoseFeatures exact = poseFeatures(tilted_joints, dims, glm::normalize(true_up));
  const PoseFeatures level_exact = poseFeatures(level_joints, dims, glm::normalize(level_up));
  ck_assert_float_eq_tol(exact.hip_height, level_exact.hip_height, 1e-3f);
  ck_assert_float_eq_tol(exact.arms[0].height, level_exact.arms[0].height, 1e-3f);
}
END_TEST

// Turned away from the camera, the person's left is the image's left.
START_TEST(test_left_turns_with_the_person) {
  Pose pose = held(KeyPose());
  const glm::quat about = glm::angleAxis(glm::radians(180.0f), glm::vec3(0, 1, 0));
  pose.rotations[0] = about * pose.rotations[0];
  const auto joints = cameraJoints(body().skeleton, pose);
  const PoseFeatures f = poseFeatures(joints, measureBody(joints), kUp);
  ck_assert_float_eq_tol(f.left_ground.x, -1.0f, 0.02f);
  ck_assert(f.arms[0].height < -0.85f);
}
END_TEST

static Suite* features_suite() {
  Suite* s = suite_create("gesture features");
  TCase* tc = tcase_create("features");
  tcase_set_timeout(tc, 120);
  tcase_add_test(tc, test_dimensions_are_bone_lengths);
  tcase_add_test(tc, test_standing_at_ease);
  tcase_add_test(tc, test_arm_features);
  tcase_add_test(tc, test_features_are_size_free);
  tcase_add_test(tc, test_up_direction);
  tcase_add_test(tc, test_left_turns_with_the_person);
  suite_add_tcase(s, tc);
  return s;
}

MOCAP_CHECK_MAIN(features_suite)
