#include "mocap/bvh_writer.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include <unistd.h>

#include <glm/gtc/quaternion.hpp>

#include "body/body_model.h"
#include "mocap/retarget.h"
#include "mocap/test_support.h"

#include "check_main.h"  // last: Check's macros (fail) clash with the standard headers

using namespace mocap;

namespace {

// How close a round trip through the file and our reader comes. The reader keeps values as
// float: an angle near 180° is then good to ~1e-5 degree and a root 4 m away to ~0.3 µm; a
// joint at the end of a chain of random rotations ~1.5 m long ends up a few micrometres off.
constexpr double kPositionToleranceMm = 5e-3;
constexpr double kRotationToleranceRad = 1e-5;

// The angle of the rotation from a to b (either sign of either), precise down to 1e-16 rad.
double angleBetween(const glm::dquat& a, const glm::dquat& b) {
  const glm::dquat d = glm::conjugate(glm::normalize(a)) * glm::normalize(b);
  return 2.0 * std::atan2(glm::length(glm::dvec3(d.x, d.y, d.z)), std::fabs(d.w));
}

glm::dquat axisRotation(int axis, double degrees) {
  glm::dvec3 v(0.0);
  v[axis] = 1.0;
  return glm::angleAxis(glm::radians(degrees), v);
}

// Rz(z)·Rx(x)·Ry(y), built independently of the writer.
glm::dquat composeZXY(const glm::dvec3& zxy) {
  return axisRotation(2, zxy[0]) * axisRotation(0, zxy[1]) * axisRotation(1, zxy[2]);
}

glm::quat randomRotation(std::mt19937& rng) {
  std::normal_distribution<float> n(0.0f, 1.0f);
  return glm::normalize(glm::quat(n(rng), n(rng), n(rng), n(rng)));
}

const BodyModel& body() {
  static const BodyModel model = loadBodyModel(kDefaultBodyName);
  return model;
}

// The short clip the element tests use too (13_32, a forward jump) on the default body.
const std::vector<Pose>& jumpPoses() {
  static const std::vector<Pose> poses =
      loadMotion(dataPath("motions/cmu/13_32.bvh"), body().skeleton).poses;
  return poses;
}

// The joint's local rotation as the reader's channels give it.
glm::dquat localRotation(const Bvh& bvh, int joint, int frame) {
  const BvhJoint& j = bvh.joints[joint];
  glm::dquat q(1.0, 0.0, 0.0, 0.0);
  for (std::size_t k = 0; k < j.channels.size(); ++k) {
    const double v = bvh.frame(frame)[j.first_channel + k];
    switch (j.channels[k]) {
      case BvhChannel::kXrotation:
        q = q * axisRotation(0, v);
        break;
      case BvhChannel::kYrotation:
        q = q * axisRotation(1, v);
        break;
      case BvhChannel::kZrotation:
        q = q * axisRotation(2, v);
        break;
      default:
        break;
    }
  }
  return q;
}

// Reads `text` back and checks every frame against forward kinematics of `poses`.
void expectRoundTrip(const std::string& text, const std::vector<Pose>& poses, LengthUnit unit,
                     const char* what) {
  const Bvh bvh = parseBvh(text, what);
  ck_assert_msg(bvh.unit == unit, "%s: read as %s", what, lengthUnitName(bvh.unit));
  ck_assert_int_eq(bvh.num_frames, static_cast<int>(poses.size()));
  ck_assert(bvh.warnings.empty());
  const double mm = millimetresPerUnit(unit);
  double worst_position = 0.0, worst_rotation = 0.0, worst_local = 0.0;
  for (int f = 0; f < bvh.num_frames; ++f) {
    const JointTransforms expected = forwardKinematics(body().skeleton, poses[f]);
    const BvhTransforms read = bvhForwardKinematics(bvh, f);
    for (int j = 0; j < kNumJoints; ++j) {
      worst_position =
          std::max(worst_position, glm::length(read.positions[j] * mm - glm::dvec3(expected.positions[j])));
      worst_rotation = std::max(worst_rotation, angleBetween(read.rotations[j], glm::dquat(expected.rotations[j])));
      worst_local = std::max(worst_local, angleBetween(localRotation(bvh, j, f), glm::dquat(poses[f].rotations[j])));
    }
  }
  std::printf("%s: worst joint %.2g mm, world rotation %.2g rad, local rotation %.2g rad\n", what,
              worst_position, worst_rotation, worst_local);
  ck_assert_msg(worst_position < kPositionToleranceMm, "%s: a joint %g mm off", what, worst_position);
  ck_assert_msg(worst_rotation < kRotationToleranceRad, "%s: a joint turned %g rad off", what, worst_rotation);
  ck_assert_msg(worst_local < kRotationToleranceRad, "%s: a local rotation %g rad off", what, worst_local);
}

}  // namespace

START_TEST(test_euler_zxy_composes_back) {
  std::mt19937 rng(7);
  for (int i = 0; i < 10000; ++i) {
    const glm::dquat q(randomRotation(rng));
    const glm::dvec3 zxy = eulerZXYDegrees(q);
    ck_assert(zxy[1] >= -90.0 && zxy[1] <= 90.0);
    ck_assert(std::fabs(zxy[0]) <= 180.0 && std::fabs(zxy[2]) <= 180.0);
    ck_assert_msg(angleBetween(composeZXY(zxy), q) < 1e-12, "case %d: %g rad", i, angleBetween(composeZXY(zxy), q));
  }
  // The angles come back as they were, within the ranges.
  const glm::dvec3 angles(-120.0, 35.0, 170.0);
  const glm::dvec3 back = eulerZXYDegrees(composeZXY(angles));
  ck_assert(glm::length(back - angles) < 1e-9);
  // Gimbal lock (x = ±90°) and close to it, where z and y are ill-conditioned (only z ± y is
  // well defined): still the same rotation.
  for (double x : {90.0, -90.0, 90.0 - 1e-7, -90.0 + 1e-9, 90.0 - 1e-11, 89.999}) {
    for (double z : {-170.0, 0.0, 40.0}) {
      const glm::dquat q = composeZXY(glm::dvec3(z, x, 25.0));
      ck_assert_msg(angleBetween(composeZXY(eulerZXYDegrees(q)), q) < 1e-12, "x %.12g z %g: %g rad", x, z,
                    angleBetween(composeZXY(eulerZXYDegrees(q)), q));
    }
  }
  // Identity and a non-normalised quaternion.
  ck_assert(glm::length(eulerZXYDegrees(glm::dquat(1, 0, 0, 0))) == 0.0);
  ck_assert(angleBetween(composeZXY(eulerZXYDegrees(glm::dquat(2, 0, 0, 2))), axisRotation(2, 90)) < 1e-12);
}
END_TEST

START_TEST(test_hierarchy_is_our_skeleton) {
  const RestSkeleton& rest = body().skeleton;
  BvhWriteOptions options;
  options.frame_time = 1.0 / 15;
  const BvhHeader header = bvhHeader(rest, options, 1);
  ck_assert(header.text.compare(header.frames_field, kBvhFramesFieldWidth, bvhFramesField(1)) == 0);
  ck_assert(header.text.compare(header.frames_field - 8, 8, "Frames: ") == 0);
  const Bvh bvh = parseBvh(header.text + bvhFrameLine(Pose::rest(rest), options), "header");
  ck_assert_int_eq(static_cast<int>(bvh.joints.size()), kNumJoints);
  ck_assert(std::fabs(bvh.frame_time - 1.0 / 15) < 1e-9);
  ck_assert_int_eq(bvh.num_channels, 6 + 3 * (kNumJoints - 1));
  for (int j = 0; j < kNumJoints; ++j) {
    const BvhJoint& joint = bvh.joints[j];
    ck_assert_msg(joint.name == kJointNames[j], "joint %d is %s", j, joint.name.c_str());
    ck_assert_int_eq(joint.parent, kJointParents[j]);
    const glm::dvec3 offset =
        j == 0 ? glm::dvec3(0.0) : glm::dvec3(rest.joints[j] - rest.joints[kJointParents[j]]);
    ck_assert(glm::length(joint.offset - offset) < 1e-4);
    const std::vector<BvhChannel> rotations{BvhChannel::kZrotation, BvhChannel::kXrotation,
                                            BvhChannel::kYrotation};
    std::vector<BvhChannel> channels = rotations;
    if (j == 0)
      channels.insert(channels.begin(), {BvhChannel::kXposition, BvhChannel::kYposition, BvhChannel::kZposition});
    ck_assert(joint.channels == channels);
    ck_assert(joint.has_end_site == joint.children.empty());
    if (joint.has_end_site) ck_assert(glm::length(joint.end_site - 0.5 * offset) < 1e-4);
  }
  // The rest pose read back: every joint where the rest skeleton has it.
  const BvhTransforms fk = bvhForwardKinematics(bvh, 0);
  for (int j = 0; j < kNumJoints; ++j)
    ck_assert(glm::length(fk.positions[j] - glm::dvec3(rest.joints[j])) < 1e-3);
}
END_TEST

START_TEST(test_clip_round_trips_in_every_unit) {
  const std::vector<Pose>& poses = jumpPoses();
  ck_assert(poses.size() > 300);
  for (LengthUnit unit : {LengthUnit::kMillimetre, LengthUnit::kCentimetre, LengthUnit::kMetre}) {
    BvhWriteOptions options;
    options.unit = unit;
    options.frame_time = 1.0 / 120;
    expectRoundTrip(formatBvh(body().skeleton, poses, options), poses, unit, lengthUnitName(unit));
  }
}
END_TEST

// Any rotation of every joint, far from what a body does, and near gimbal lock.
START_TEST(test_random_poses_round_trip) {
  std::mt19937 rng(11);
  std::vector<Pose> poses(200);
  for (std::size_t i = 0; i < poses.size(); ++i) {
    Pose& pose = poses[i];
    pose.root = glm::vec3(-1500.0f + 15.0f * i, 900.0f, -3500.0f + 7.0f * i);
    for (int j = 0; j < kNumJoints; ++j) pose.rotations[j] = randomRotation(rng);
    if (i % 10 == 0)
      pose.rotations[index(Joint::LEFT_ARM)] =
          glm::quat(composeZXY(glm::dvec3(30.0, (i % 20 ? 90.0 : -90.0), -60.0)));
  }
  BvhWriteOptions options;
  options.unit = LengthUnit::kCentimetre;
  expectRoundTrip(formatBvh(body().skeleton, poses, options), poses, LengthUnit::kCentimetre, "random");
}
END_TEST

// A streaming writer rewrites the count in place: the file stays one a reader takes.
START_TEST(test_frames_field_rewritten_in_place) {
  const std::vector<Pose>& poses = jumpPoses();
  const BvhWriteOptions options;
  BvhHeader header = bvhHeader(body().skeleton, options, 0);
  std::string text = header.text;
  for (int f = 0; f < 5; ++f) text += bvhFrameLine(poses[f], options);
  const std::size_t length = text.size();
  text.replace(header.frames_field, kBvhFramesFieldWidth, bvhFramesField(5));
  ck_assert_uint_eq(text.size(), length);
  ck_assert_int_eq(parseBvh(text, "five").num_frames, 5);
  // One row ahead of the count (a writer stopped between the row and the count): still read.
  text.replace(header.frames_field, kBvhFramesFieldWidth, bvhFramesField(4));
  const Bvh ahead = parseBvh(text, "ahead");
  ck_assert_int_eq(ahead.num_frames, 4);
  ck_assert_int_eq(static_cast<int>(ahead.warnings.size()), 1);
  ck_assert(bvhFramesField(kMaxBvhFrames).size() == static_cast<std::size_t>(kBvhFramesFieldWidth));
}
END_TEST

START_TEST(test_files_and_bad_arguments) {
  const std::vector<Pose> poses(jumpPoses().begin(), jumpPoses().begin() + 3);
  const std::string path =
      (std::filesystem::temp_directory_path() / ("bvh_writer_test_" + std::to_string(::getpid()) + ".bvh")).string();
  BvhWriteOptions options;
  options.unit = LengthUnit::kMetre;
  writeBvh(path, body().skeleton, poses, options);
  const Bvh bvh = readBvh(path);
  ck_assert_int_eq(bvh.num_frames, 3);
  ck_assert(bvh.unit == LengthUnit::kMetre);
  std::filesystem::remove(path);

  mocap::test::expectMotionError([&] { writeBvh("/nonexistent/dir/out.bvh", body().skeleton, poses, options); },
                                 "/nonexistent/dir/out.bvh", 0, "cannot create", "unwritable path");
  const auto throwsInvalid = [](const std::function<void()>& f) {
    try {
      f();
    } catch (const std::invalid_argument&) {
      return true;
    }
    return false;
  };
  ck_assert(throwsInvalid([&] { formatBvh(body().skeleton, {}, options); }));
  ck_assert(throwsInvalid([&] { bvhFramesField(-1); }));
  ck_assert(throwsInvalid([&] { bvhFramesField(kMaxBvhFrames + 1); }));
  BvhWriteOptions bad = options;
  bad.frame_time = 0.0;
  ck_assert(!bad.Check());
  ck_assert(throwsInvalid([&] { bvhHeader(body().skeleton, bad, 1); }));
  bad = options;
  bad.unit = LengthUnit::kAuto;
  ck_assert(!bad.Check());
  ck_assert(throwsInvalid([&] { bvhFrameLine(poses[0], bad); }));
  Pose broken = poses[0];
  broken.root.x = std::nanf("");
  ck_assert(throwsInvalid([&] { bvhFrameLine(broken, options); }));
}
END_TEST

Suite* bvhWriterSuite() {
  Suite* s = suite_create("bvh_writer");
  TCase* tc = tcase_create("write");
  tcase_set_timeout(tc, 120);
  tcase_add_test(tc, test_euler_zxy_composes_back);
  tcase_add_test(tc, test_hierarchy_is_our_skeleton);
  tcase_add_test(tc, test_clip_round_trips_in_every_unit);
  tcase_add_test(tc, test_random_poses_round_trip);
  tcase_add_test(tc, test_frames_field_rewritten_in_place);
  tcase_add_test(tc, test_files_and_bad_arguments);
  suite_add_tcase(s, tc);
  return s;
}

MOCAP_CHECK_MAIN(bvhWriterSuite)
