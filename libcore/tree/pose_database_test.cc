#include "tree/pose_database.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "body/body_model.h"
#include "mocap/retarget.h"

#include "check_main.h"  // last: Check's macros (fail) clash with the standard headers

using namespace mocap;

namespace {

constexpr float kPi = 3.14159265358979f;

glm::quat randomRotation(std::mt19937& rng) {
  std::normal_distribution<float> n(0.0f, 1.0f);
  return glm::normalize(glm::quat(n(rng), n(rng), n(rng), n(rng)));
}

Pose randomPose(std::mt19937& rng) {
  Pose p;
  std::uniform_real_distribution<float> u(-500.0f, 500.0f);
  p.root = glm::vec3(u(rng), 900.0f + u(rng) * 0.2f, u(rng));
  for (glm::quat& q : p.rotations) q = randomRotation(rng);
  return p;
}

const BodyModel& body() {
  static const BodyModel b = loadBodyModel();
  return b;
}

}  // namespace

START_TEST(test_mirror_joints_swap_sides) {
  for (int j = 0; j < kNumJoints; ++j) {
    const int m = mirrorJoint(j);
    ck_assert_int_eq(mirrorJoint(m), j);
    const std::string a(kJointNames[j]), b(kJointNames[m]);
    if (a.rfind("Left", 0) == 0)
      ck_assert(b == "Right" + a.substr(4));
    else if (a.rfind("Right", 0) == 0)
      ck_assert(b == "Left" + a.substr(5));
    else
      ck_assert_int_eq(m, j);
    // A joint's part mirrors with it.
    ck_assert_int_eq(index(mirrorPart(kJointParts[j])), index(kJointParts[m]));
  }
}
END_TEST

START_TEST(test_mirrored_pose_is_the_mirror_image) {
  // On our (symmetric) skeleton, the mirrored pose puts each joint where the mirror image of its
  // partner was: FK(mirror(p))[m(j)] = S·FK(p)[j] with S the reflection x → −x.
  std::mt19937 rng(1);
  const RestSkeleton& s = body().skeleton;
  for (int k = 0; k < 50; ++k) {
    const Pose p = randomPose(rng);
    const JointTransforms a = forwardKinematics(s, p), b = forwardKinematics(s, mirrorPose(p));
    for (int j = 0; j < kNumJoints; ++j) {
      const glm::vec3 want(-a.positions[j].x, a.positions[j].y, a.positions[j].z);
      ck_assert_float_lt(glm::length(b.positions[mirrorJoint(j)] - want), 1.0f);
    }
    const Pose twice = mirrorPose(mirrorPose(p));
    for (int j = 0; j < kNumJoints; ++j) ck_assert_float_gt(std::fabs(glm::dot(twice.rotations[j], p.rotations[j])), 1.0f - 1e-6f);
  }
}
END_TEST

START_TEST(test_config_and_heading_round_trip) {
  std::mt19937 rng(2);
  for (int k = 0; k < 200; ++k) {
    const Pose p = randomPose(rng);
    float heading = -1.0f;
    const PoseConfig c = toConfig(p, &heading);
    ck_assert(heading >= 0.0f && heading < 2.0f * kPi);
    // The configuration's root has no turn about the vertical left.
    ck_assert_float_lt(std::fabs(std::remainder(headingOf(c.rotations[0]), 2.0f * kPi)), 1e-4f);
    const Pose back = toPose(c, heading);
    ck_assert_float_eq(back.root.x, 0.0f);
    ck_assert_float_eq(back.root.z, 0.0f);
    ck_assert_float_eq(back.root.y, p.root.y);
    for (int j = 0; j < kNumJoints; ++j) ck_assert_float_gt(std::fabs(glm::dot(back.rotations[j], p.rotations[j])), 1.0f - 1e-5f);
    // Turning by h adds h to the heading.
    const Pose turned = toPose(c, heading + 1.0f);
    const float h2 = headingOf(turned.rotations[0]);
    ck_assert_float_lt(std::fabs(std::remainder(h2 - heading - 1.0f, 2.0f * kPi)), 1e-3f);
  }
}
END_TEST

START_TEST(test_duplicate_rule) {
  // The paper's rule on one clip: kept configurations pairwise differ by more than the threshold
  // in some joint angle (or in height), also against each other's mirror images; every frame
  // is within the threshold of a kept configuration or its mirror.
  PoseDatabaseOptions o;
  o.motions = {bundledMotionPath("13_32")};
  o.sweeps = false;
  o.dedup_angle_deg = 12.0f;
  o.poses = 100000;
  const PoseDatabase db = buildPoseDatabase(body().skeleton, o);
  const float threshold = 12.0f * kPi / 180.0f;
  ck_assert_int_gt(static_cast<int>(db.configs.size()), 10);
  ck_assert_int_lt(static_cast<int>(db.configs.size()), static_cast<int>(db.clip_frames));
  auto duplicate = [&](const PoseConfig& a, const PoseConfig& b) {
    return maxJointAngle(a, b) <= threshold * 0.999f && std::fabs(a.height - b.height) <= o.dedup_height_mm;
  };
  for (std::size_t i = 0; i < db.configs.size(); ++i)
    for (std::size_t j = 0; j < i; ++j) {
      ck_assert(!duplicate(db.configs[i], db.configs[j]));
      ck_assert(!duplicate(db.configs[i], mirrorConfig(db.configs[j])));
    }
  const Motion m = loadMotion(bundledMotionPath("13_32"), body().skeleton);
  for (const Pose& p : m.poses) {
    const PoseConfig c = toConfig(p);
    bool covered = false;
    for (const PoseConfig& k : db.configs)
      covered = covered || (maxJointAngle(c, k) <= threshold * 1.001f && std::fabs(c.height - k.height) <= o.dedup_height_mm) ||
                (maxJointAngle(c, mirrorConfig(k)) <= threshold * 1.001f &&
                 std::fabs(c.height - k.height) <= o.dedup_height_mm);
    ck_assert(covered);
  }
}
END_TEST

START_TEST(test_headings_cover_the_circle) {
  PoseDatabaseOptions o;
  o.motions = {bundledMotionPath("13_39")};
  o.poses = 4001;
  const PoseDatabase db = buildPoseDatabase(body().skeleton, o);
  ck_assert(db.mirrored);
  ck_assert_uint_eq(db.size(), 4002u);  // rounded up to even
  ck_assert_uint_eq(db.poses.size(), 2001u);
  std::vector<std::vector<float>> per(db.configs.size());
  for (const PoseDatabase::Entry& e : db.poses) {
    ck_assert(e.config < db.configs.size());
    ck_assert(e.heading >= 0.0f && e.heading < 2.0f * kPi + 1e-4f);
    per[e.config].push_back(e.heading);
  }
  // Each configuration's headings are evenly spaced round the vertical; together they cover it.
  std::vector<int> bins(36, 0);
  for (std::vector<float>& h : per) {
    ck_assert(!h.empty());
    std::sort(h.begin(), h.end());
    for (std::size_t i = 1; i < h.size(); ++i) ck_assert_float_lt(std::fabs(h[i] - h[i - 1] - 2.0f * kPi / h.size()), 1e-3f);
    for (const float v : h) ++bins[static_cast<std::size_t>(std::fmod(v, 2.0f * kPi) / (2.0f * kPi) * 36) % 36];
  }
  for (const int b : bins) ck_assert_int_gt(b, 0);
  // Fewer poses than configurations: a subset, one heading each.
  o.poses = 20;
  const PoseDatabase few = buildPoseDatabase(body().skeleton, o);
  ck_assert_uint_eq(few.size(), 20u);
  ck_assert_uint_eq(few.configs.size(), 10u);
}
END_TEST

START_TEST(test_sweeps_stand_on_the_ground) {
  const RestSkeleton& s = body().skeleton;
  const std::vector<PoseConfig> sweeps = sweepConfigs(s);
  ck_assert_int_gt(static_cast<int>(sweeps.size()), 500);
  const float rest_low = std::min(s.joints[index(Joint::LEFT_TOE_BASE)].y, s.joints[index(Joint::LEFT_FOOT)].y);
  int crouched = 0, raised = 0;
  for (const PoseConfig& c : sweeps) {
    const JointTransforms t = forwardKinematics(s, toPose(c, 0.0f));
    float low = 1e9f;
    for (const Joint f : {Joint::LEFT_FOOT, Joint::LEFT_TOE_BASE, Joint::RIGHT_FOOT, Joint::RIGHT_TOE_BASE})
      low = std::min(low, t.positions[index(f)].y);
    ck_assert_float_lt(std::fabs(low - rest_low), 1.0f);
    for (const glm::quat& q : c.rotations) ck_assert(std::isfinite(q.w) && std::fabs(glm::length(q) - 1.0f) < 1e-3f);
    if (c.height < s.joints[0].y - 150.0f) ++crouched;
    // A hand above the head: raising arms, the transfigure pose, attack 2.
    if (t.positions[index(Joint::RIGHT_HAND)].y > t.positions[index(Joint::HEAD)].y + 100.0f) ++raised;
  }
  ck_assert_int_gt(crouched, 10);
  ck_assert_int_gt(raised, 50);
}
END_TEST

START_TEST(test_default_motions_hold_clips_out) {
  const std::vector<std::string> held = heldOutMotionNames();
  ck_assert(std::find(held.begin(), held.end(), "cmuGolf") != held.end());
  ck_assert(std::find(held.begin(), held.end(), "01_01") != held.end());
  PoseDatabaseOptions o;
  o.poses = 2000;
  o.sweeps = false;
  const PoseDatabase db = buildPoseDatabase(body().skeleton, o);
  for (const std::string& h : held) ck_assert(std::find(db.motions.begin(), db.motions.end(), h) == db.motions.end());
  ck_assert_uint_eq(db.motions.size(), bundledMotionNames().size() - held.size());
}
END_TEST

static Suite* poseDatabaseSuite(void) {
  Suite* s = suite_create("pose_database");
  TCase* tc = tcase_create("core");
  tcase_set_timeout(tc, 60);
  tcase_add_test(tc, test_mirror_joints_swap_sides);
  tcase_add_test(tc, test_mirrored_pose_is_the_mirror_image);
  tcase_add_test(tc, test_config_and_heading_round_trip);
  tcase_add_test(tc, test_duplicate_rule);
  tcase_add_test(tc, test_headings_cover_the_circle);
  tcase_add_test(tc, test_sweeps_stand_on_the_ground);
  tcase_add_test(tc, test_default_motions_hold_clips_out);
  suite_add_tcase(s, tc);
  return s;
}

MOCAP_CHECK_MAIN(poseDatabaseSuite)
