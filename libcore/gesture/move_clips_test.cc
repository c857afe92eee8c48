#include "gesture/move_clips.h"

#include <array>
#include <cmath>
#include <functional>
#include <stdexcept>
#include <string>

#include "body/body_model.h"
#include "mocap/bvh.h"
#include "mocap/retarget.h"
#include "util/data_path.h"

#include "mocap/joint_map.h"
#include "check_main.h"  // last: Check's macros clash with the standard headers

using namespace mocap;

namespace {

const BodyModel& body() {
  static const BodyModel b = loadBodyModel(kDefaultBodyName);
  return b;
}

struct Clip {
  std::string name;
  std::vector<KeyFrame> keys;
};

std::vector<Clip> clips() {
  std::vector<Clip> out;
  for (int m = 0; m < kNumMoves; ++m)
    out.push_back({moveName(static_cast<Move>(m)), moveKeys(static_cast<Move>(m))});
  out.push_back({"all-moves", allMovesKeys()});
  return out;
}

std::string committed(const std::string& name) { return dataPath("motions/moves/" + name + ".bvh"); }

bool throwsInvalid(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument&) {
    return true;
  }
  return false;
}

}  // namespace

// models/motions/moves holds what make_move_clips writes today (to the digits written).
START_TEST(test_committed_clips_are_up_to_date) {
  for (const Clip& clip : clips()) {
    const Bvh file = readBvh(committed(clip.name));
    const std::vector<Pose> poses = animate(body().skeleton, clip.keys, kMoveClipFps);
    const Bvh fresh = parseBvh(moveClipBvh(body().skeleton, poses, kMoveClipFps), clip.name);
    ck_assert_msg(file.num_frames == fresh.num_frames && file.num_channels == fresh.num_channels,
                  "%s: %d frames of %d channels committed, %d of %d made; run make_move_clips",
                  clip.name.c_str(), file.num_frames, file.num_channels, fresh.num_frames,
                  fresh.num_channels);
    ck_assert_double_eq_tol(file.frame_time, 1.0 / kMoveClipFps, 1e-9);
    double worst = 0.0;
    for (size_t i = 0; i < file.values.size(); ++i)
      worst = std::max(worst, std::abs(static_cast<double>(file.values[i]) - fresh.values[i]));
    ck_assert_msg(worst < 1e-3, "%s differs from what make_move_clips makes by %g; run it", clip.name.c_str(),
                  worst);
  }
}
END_TEST

// Our reader plays them (through the CMU map, thanks to the fixed hip joints), frame for frame,
// with the joints where the keys put them.
START_TEST(test_clips_load_as_keyed) {
  for (const Clip& clip : clips()) {
    const Motion motion = loadMotion(committed(clip.name), body().skeleton);
    const std::vector<Pose> keyed = animate(body().skeleton, clip.keys, kMoveClipFps);
    ck_assert_str_eq(motion.joint_map.c_str(), "gst-mocap");
    ck_assert_int_eq(motion.first_source_frame, 0);
    ck_assert_int_eq(motion.poses.size(), keyed.size());
    ck_assert_double_eq_tol(motion.frame_time, 1.0 / kMoveClipFps, 1e-9);
    float worst = 0.0f;
    for (size_t f = 0; f < keyed.size(); f += 7) {
      const JointTransforms a = forwardKinematics(body().skeleton, motion.poses[f]);
      const JointTransforms b = forwardKinematics(body().skeleton, keyed[f]);
      // retargeting starts the clip with the hips above the origin, as the keys do (to the sway)
      const glm::vec3 shift = motion.poses[0].root - keyed[0].root;
      for (int j = 0; j < kNumJoints; ++j)
        worst = std::max(worst,
                         glm::length(a.positions[j] - (b.positions[j] + glm::vec3(shift.x, 0.0f, shift.z))));
    }
    ck_assert_msg(worst < 1.0f, "%s: joints %.2f mm from the keyed ones", clip.name.c_str(), worst);
  }
}
END_TEST

START_TEST(test_clip_lengths) {
  for (const Clip& clip : clips()) {
    const double length = clip.keys.back().time - clip.keys.front().time;
    if (clip.name == "all-moves")
      ck_assert_double_eq_tol(length, allMovesSchedule().back().end + 1.0, 1e-9);
    else
      ck_assert_msg(length >= 2.0 && length <= 4.0, "%s lasts %.2f s", clip.name.c_str(), length);
    ck_assert_int_eq(animate(body().skeleton, clip.keys, kMoveClipFps).size(),
                     static_cast<size_t>(std::lround(length * kMoveClipFps)) + 1);
  }
  const std::vector<ScheduledMove> schedule = allMovesSchedule();
  ck_assert_int_eq(schedule.size(), 6);
  for (size_t i = 1; i < schedule.size(); ++i)
    ck_assert_double_eq_tol(schedule[i].start, schedule[i - 1].end + 1.0, 1e-9);
}
END_TEST

// The legs' inverse kinematics keeps the feet where the keys put them, and bends the knees
// forward; the arms' puts the wrists where the keys aim them.
START_TEST(test_inverse_kinematics) {
  const RestSkeleton& rest = body().skeleton;
  const std::vector<Pose> crouch = animate(rest, moveKeys(Move::kCrouch), kMoveClipFps);
  const JointTransforms first = forwardKinematics(rest, crouch.front());
  float drift = 0.0f;
  for (const Pose& p : crouch) {
    const JointTransforms t = forwardKinematics(rest, p);
    for (Joint ankle : {Joint::LEFT_FOOT, Joint::RIGHT_FOOT})
      drift = std::max(drift, glm::length(t.positions[index(ankle)] - first.positions[index(ankle)]));
  }
  ck_assert_msg(drift < 1.0f, "the feet slide %.2f mm in the crouch", drift);
  const JointTransforms deep = forwardKinematics(rest, crouch[static_cast<size_t>(1.3 * kMoveClipFps)]);
  for (auto [hip, knee, ankle] :
       {std::array<Joint, 3>{Joint::LEFT_UP_LEG, Joint::LEFT_LEG, Joint::LEFT_FOOT},
        std::array<Joint, 3>{Joint::RIGHT_UP_LEG, Joint::RIGHT_LEG, Joint::RIGHT_FOOT}}) {
    const glm::vec3 h = deep.positions[index(hip)], k = deep.positions[index(knee)],
                    a = deep.positions[index(ankle)];
    ck_assert_msg(k.z > 0.5f * (h.z + a.z) + 100.0f, "knee at z %.0f, hip %.0f, ankle %.0f", k.z, h.z, a.z);
    ck_assert_msg(h.y < rest.joints[index(hip)].y - 400.0f, "hip joint only down to %.0f", h.y);
  }

  // A wrist aimed straight out to the side at 80 % of the arm's reach gets there.
  KeyPose key;
  key.arms[0].direction = {1.0f, 0.0f, 0.0f};
  key.arms[0].reach = 0.8f;
  key.arms[0].elbow = {0.0f, -1.0f, 0.0f};
  const Pose p = animate(rest, {{0.0, key}, {0.1, key}}, 10.0).front();
  const JointTransforms t = forwardKinematics(rest, p);
  const glm::vec3 shoulder = t.positions[index(Joint::LEFT_ARM)],
                  wrist = t.positions[index(Joint::LEFT_HAND)];
  const glm::vec3 elbow = t.positions[index(Joint::LEFT_FORE_ARM)];
  const float arm =
      glm::length(rest.joints[index(Joint::LEFT_FORE_ARM)] - rest.joints[index(Joint::LEFT_ARM)]) +
      glm::length(rest.joints[index(Joint::LEFT_HAND)] - rest.joints[index(Joint::LEFT_FORE_ARM)]);
  ck_assert_float_eq_tol(glm::length(wrist - shoulder), 0.8f * arm, 0.5f);
  const glm::vec3 chest_x = glm::quat(t.rotations[index(Joint::SPINE1)]) * glm::vec3(1, 0, 0);
  ck_assert_msg(glm::dot(glm::normalize(wrist - shoulder), chest_x) > 0.999f,
                "the wrist is not out to the side");
  ck_assert_msg(elbow.y < shoulder.y - 50.0f, "the elbow points down: %.0f vs shoulder %.0f", elbow.y,
                shoulder.y);
}
END_TEST

START_TEST(test_mirrored) {
  for (const KeyFrame& k : moveKeys(Move::kSwingRightArm)) {
    const KeyPose twice = mirrored(mirrored(k.pose));
    ck_assert(twice.hips == k.pose.hips && twice.feet[0] == k.pose.feet[0] &&
              twice.feet[1] == k.pose.feet[1]);
    ck_assert(twice.arms[1].direction == k.pose.arms[1].direction && twice.spine_yaw == k.pose.spine_yaw);
  }
  // A step to the right is the step to the left seen in a mirror (to the idle sway).
  const RestSkeleton& rest = body().skeleton;
  const std::vector<Pose> left = animate(rest, moveKeys(Move::kSidestepLeft), kMoveClipFps);
  const std::vector<Pose> right = animate(rest, moveKeys(Move::kSidestepRight), kMoveClipFps);
  ck_assert_int_eq(left.size(), right.size());
  for (size_t f = 0; f < left.size(); f += 5) {
    const JointTransforms l = forwardKinematics(rest, left[f]), r = forwardKinematics(rest, right[f]);
    const glm::vec3 lf = l.positions[index(Joint::LEFT_FOOT)], rf = r.positions[index(Joint::RIGHT_FOOT)];
    ck_assert_msg(std::abs(lf.x + rf.x) < 1.0f && std::abs(lf.y - rf.y) < 1.0f, "frame %zu: feet %.0f, %.0f",
                  f, lf.x, rf.x);
  }
  ck_assert(forwardKinematics(rest, right.back()).positions[0].x < -300.0f);
}
END_TEST

START_TEST(test_bvh_is_our_skeleton) {
  const std::vector<Pose> poses = animate(body().skeleton, moveKeys(Move::kCrouch), kMoveClipFps);
  const std::string text = moveClipBvh(body().skeleton, poses, kMoveClipFps);
  const Bvh bvh = parseBvh(text, "crouch");
  ck_assert_int_eq(bvh.joints.size(), kNumJoints);
  ck_assert_int_eq(bvh.num_channels, 6 + 3 * (kNumJoints - 1));
  ck_assert_str_eq(detectJointMap(bvh).name.c_str(), "gst-mocap");
  // every joint where forward kinematics puts it
  const BvhTransforms t = bvhForwardKinematics(bvh, 40);
  const JointTransforms ours = forwardKinematics(body().skeleton, poses[40]);
  for (int j = 0; j < kNumJoints; ++j) {
    const int b = bvh.findJoint(kJointNames[j]);
    ck_assert_int_ge(b, 0);
    ck_assert_msg(glm::length(glm::vec3(t.positions[b]) - ours.positions[j]) < 0.01f, "%s moved",
                  std::string(kJointNames[j]).c_str());
  }
}
END_TEST

START_TEST(test_bad_input) {
  const RestSkeleton& rest = body().skeleton;
  const KeyPose pose;
  ck_assert(throwsInvalid([&] { animate(rest, {{0.0, pose}}, 30.0); }));
  ck_assert(throwsInvalid([&] { animate(rest, {{0.0, pose}, {0.0, pose}}, 30.0); }));
  ck_assert(throwsInvalid([&] { animate(rest, {{0.0, pose}, {1.0, pose}}, 0.0); }));
  ck_assert(throwsInvalid([&] { allMovesSchedule(0.0); }));
  // A held pose is held: between two equal keys nothing moves but the idle sway (millimetres).
  const std::vector<Pose> still = animate(rest, {{0.0, pose}, {2.0, pose}}, 10.0);
  for (const Pose& p : still) ck_assert_float_eq_tol(p.root.y, still.front().root.y, 1.0f);
}
END_TEST

static Suite* move_clips_suite() {
  Suite* s = suite_create("gesture move clips");
  TCase* tc = tcase_create("move clips");
  tcase_set_timeout(tc, 120);
  tcase_add_test(tc, test_committed_clips_are_up_to_date);
  tcase_add_test(tc, test_clips_load_as_keyed);
  tcase_add_test(tc, test_clip_lengths);
  tcase_add_test(tc, test_inverse_kinematics);
  tcase_add_test(tc, test_mirrored);
  tcase_add_test(tc, test_bvh_is_our_skeleton);
  tcase_add_test(tc, test_bad_input);
  suite_add_tcase(s, tc);
  return s;
}

MOCAP_CHECK_MAIN(move_clips_suite)
