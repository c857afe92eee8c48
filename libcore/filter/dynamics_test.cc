#include "filter/dynamics.h"

#include <cmath>

#include "body/body_model.h"
#include "check_main.h"
#include "mocap/retarget.h"
#include "util/data_path.h"

using namespace mocap;

// The defaults are what learning over the bundled clips gives.
START_TEST(test_defaults_are_learnt_from_the_clips) {
  const BodyModel body = loadBodyModel();
  std::vector<Motion> motions;
  for (const char* clip : {"01_01", "01_03", "02_02_daz", "03_03_daz", "10_01", "12_03", "131_01", "131_02",
                           "131_03", "13_29", "13_32", "13_39", "13_40", "13_41", "13_42", "cmuGolf"})
    motions.push_back(loadMotion(dataPath(std::string("motions/cmu/") + clip + ".bvh"), body.skeleton));
  const TransitionModel learnt = TransitionModel::learn(motions, 30.0);
  const TransitionModel defaults = TransitionModel::defaults();
  for (int p = 0; p < kNumBodyParts; ++p)
    ck_assert_msg(std::fabs(learnt.speed[p] / defaults.speed[p] - 1.0f) < 0.03f, "%s: learnt %.3f default %.3f",
                  std::string(kBodyPartNames[p]).c_str(), learnt.speed[p], defaults.speed[p]);
  // arms move faster than the torso
  ck_assert(defaults.speed[index(BodyPart::LEFT_UPPER_ARM)] > 2 * defaults.speed[index(BodyPart::TORSO)]);
}
END_TEST

START_TEST(test_pose_distance) {
  Pose a, b;
  std::array<float, kNumJoints> inv;
  inv.fill(1.0f);
  float root = -1.0f;
  auto total = [&](const Pose& x, const Pose& y) {
    const auto parts = partDistances2(x, y, inv, root);
    float sum = 0.0f;
    for (float v : parts) sum += v;
    return sum;
  };
  ck_assert_float_eq(total(a, a), 0.0f);
  ck_assert_float_eq(root, 0.0f);
  // 0.2 rad at the left elbow: θ² ≈ 0.04, in the left lower arm's part
  const Joint elbow = Joint::LEFT_FORE_ARM;
  b.rotations[index(elbow)] = glm::angleAxis(0.2f, glm::vec3(1, 0, 0));
  ck_assert(std::fabs(partDistances2(a, b, inv, root)[index(kJointParts[index(elbow)])] - 0.04f) < 0.001f);
  ck_assert(std::fabs(total(a, b) - 0.04f) < 0.001f);
  // weighted by its σ
  inv[index(elbow)] = 4.0f;
  ck_assert(std::fabs(total(a, b) - 0.16f) < 0.004f);
  // the quaternion's sign does not matter
  Pose c = b;
  c.rotations[index(elbow)] = -c.rotations[index(elbow)];
  ck_assert(std::fabs(total(b, c)) < 1e-6f);
  // fingers do not count
  Pose d;
  d.rotations[index(Joint::LEFT_HAND_FINGER1)] = glm::angleAxis(1.0f, glm::vec3(0, 0, 1));
  ck_assert_float_eq(total(a, d), 0.0f);
  // the root's rotation comes apart: a half turn about the vertical is θ² = π²
  Pose e;
  e.rotations[0] = glm::angleAxis(3.14159265f, glm::vec3(0, 1, 0));
  ck_assert_float_eq(total(a, e), 0.0f);
  ck_assert_msg(std::fabs(root - 8.0f) < 1e-4f, "root %f", root);  // 8(1 − cos(π/2)): the approximation
}
END_TEST

// DM2 raises σ by m for the hidden parts only; DM1 never.
START_TEST(test_dm2_raises_sigma_of_hidden_parts_only) {
  const TransitionModel model = TransitionModel::defaults();
  std::array<bool, kNumBodyParts> hidden{};
  hidden[index(BodyPart::RIGHT_LOWER_ARM)] = true;
  hidden[index(BodyPart::RIGHT_HAND)] = true;
  const double dt = 1.0 / 30;
  const auto dm1 = frameSigmas(model, dt, Dynamics::kDm1, hidden, 5.0);
  const auto dm2 = frameSigmas(model, dt, Dynamics::kDm2, hidden, 5.0);
  for (int p = 0; p < kNumBodyParts; ++p) {
    ck_assert(std::fabs(dm1[p] - model.speed[p] * dt) < 1e-12);
    const double expected = model.speed[p] * dt * (hidden[p] ? 5.0 : 1.0);
    ck_assert_msg(std::fabs(dm2[p] - expected) < 1e-12, "part %d", p);
  }
}
END_TEST

static Suite* dynamics_suite(void) {
  Suite* s = suite_create("dynamics");
  TCase* tc = tcase_create("transition");
  tcase_set_timeout(tc, 120);
  tcase_add_test(tc, test_defaults_are_learnt_from_the_clips);
  tcase_add_test(tc, test_pose_distance);
  tcase_add_test(tc, test_dm2_raises_sigma_of_hidden_parts_only);
  suite_add_tcase(s, tc);
  return s;
}

MOCAP_CHECK_MAIN(dynamics_suite)
