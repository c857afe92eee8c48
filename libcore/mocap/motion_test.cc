#include "mocap/motion.h"

#include <cmath>

#include "mocap/retarget.h"
#include "mocap/test_support.h"

#include "check_main.h"  // last: Check's macros (fail) clash with the standard headers

using namespace mocap;

namespace {

// Three poses 0.1 s apart: the left arm turning 0°, 60°, 120° about z; the root walking along x.
Motion threePoses() {
  Motion motion;
  motion.name = "three";
  motion.frame_time = 0.1;
  for (int i = 0; i < 3; ++i) {
    Pose pose;
    pose.root = glm::vec3(100.0f * i, 900.0f, 0.0f);
    pose.rotations[index(Joint::LEFT_ARM)] = glm::angleAxis(glm::radians(60.0f * i), glm::vec3(0, 0, 1));
    motion.poses.push_back(pose);
  }
  return motion;
}

float armAngle(const Pose& pose) {
  const glm::quat q = pose.rotations[index(Joint::LEFT_ARM)];
  return glm::degrees(2.0f * std::acos(std::min(1.0f, std::fabs(q.w))));
}

}  // namespace

START_TEST(test_sample_between_frames) {
  const Motion motion = threePoses();
  ck_assert(std::fabs(motion.duration() - 0.2) < 1e-12);
  // On the frames: the frames themselves.
  for (int i = 0; i < 3; ++i) {
    const Pose p = samplePose(motion, 0.1 * i);
    ck_assert(std::fabs(p.root.x - 100.0f * i) < 1e-3f);
    ck_assert(std::fabs(armAngle(p) - 60.0f * i) < 1e-2f);
  }
  // A quarter of the way from frame 1 to 2: slerp turns by a quarter of the angle.
  const Pose p = samplePose(motion, 0.125);
  ck_assert(std::fabs(p.root.x - 125.0f) < 1e-3f);
  ck_assert_msg(std::fabs(armAngle(p) - 75.0f) < 1e-2f, "arm at %f°", armAngle(p));
  ck_assert(std::fabs(glm::length(p.rotations[index(Joint::LEFT_ARM)]) - 1.0f) < 1e-6f);
  // Outside the clip without looping: clamped.
  ck_assert(std::fabs(samplePose(motion, -3.0).root.x - 0.0f) < 1e-3f);
  ck_assert(std::fabs(samplePose(motion, 7.0).root.x - 200.0f) < 1e-3f);
}
END_TEST

START_TEST(test_sample_looping) {
  const Motion motion = threePoses();
  // Period 0.2 s: 0.45 s is 0.05 s in; −0.05 s is 0.15 s in.
  ck_assert(std::fabs(samplePose(motion, 0.45, true).root.x - 50.0f) < 1e-2f);
  ck_assert(std::fabs(samplePose(motion, -0.05, true).root.x - 150.0f) < 1e-2f);
  ck_assert(std::fabs(armAngle(samplePose(motion, 0.45, true)) - 30.0f) < 1e-2f);
  ck_assert(std::fabs(samplePose(motion, 0.2 * 1000 + 0.1, true).root.x - 100.0f) < 1e-1f);
}
END_TEST

// Slerp takes the shorter way even when consecutive quaternions have opposite signs.
START_TEST(test_sample_shortest_path) {
  Motion motion = threePoses();
  motion.poses[1].rotations[index(Joint::LEFT_ARM)] = -motion.poses[1].rotations[index(Joint::LEFT_ARM)];
  ck_assert(std::fabs(armAngle(samplePose(motion, 0.05)) - 30.0f) < 1e-2f);
  ck_assert(std::fabs(armAngle(samplePose(motion, 0.15)) - 90.0f) < 1e-2f);
}
END_TEST

START_TEST(test_sample_edge_cases) {
  Motion motion = threePoses();
  motion.poses.resize(1);
  ck_assert(motion.duration() == 0.0);
  ck_assert(std::fabs(samplePose(motion, 5.0, true).root.x) < 1e-6f);
  motion.poses.clear();
  bool threw = false;
  try {
    samplePose(motion, 0.0);
  } catch (const std::invalid_argument&) {
    threw = true;
  }
  ck_assert(threw);
}
END_TEST

// A real clip resampled at another rate: 120 fps sampled at 30 fps lands on every fourth frame.
START_TEST(test_resample_a_clip) {
  const Motion motion = loadMotion(dataPath("motions/cmu/13_40.bvh"), mocap::test::aPoseSkeleton());
  ck_assert(std::fabs(1.0 / motion.frame_time - 120.0) < 0.01);
  for (int k = 0; 4 * k < static_cast<int>(motion.poses.size()); k += 10) {
    const Pose p = samplePose(motion, k * 4 * motion.frame_time);
    const Pose& q = motion.poses[4 * k];
    ck_assert(glm::length(p.root - q.root) < 1e-2f);
    for (int j = 0; j < kNumJoints; ++j)
      ck_assert(std::fabs(std::fabs(glm::dot(p.rotations[j], q.rotations[j])) - 1.0f) < 1e-5f);
  }
}
END_TEST

static Suite* motion_suite(void) {
  Suite* s = suite_create("motion");
  TCase* tc = tcase_create("sampling");
  tcase_add_test(tc, test_sample_between_frames);
  tcase_add_test(tc, test_sample_looping);
  tcase_add_test(tc, test_sample_shortest_path);
  tcase_add_test(tc, test_sample_edge_cases);
  tcase_add_test(tc, test_resample_a_clip);
  suite_add_tcase(s, tc);
  return s;
}

MOCAP_CHECK_MAIN(motion_suite)
