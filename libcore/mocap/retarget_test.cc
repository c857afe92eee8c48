#include "mocap/retarget.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

#include <glm/gtc/matrix_transform.hpp>

#include "mocap/test_support.h"

#include "check_main.h"  // last: Check's macros (fail) clash with the standard headers

using namespace mocap;
using mocap::test::aPoseSkeleton;
using mocap::test::expectMotionError;

namespace {

double angleDegrees(const glm::dvec3& a, const glm::dvec3& b) {
  return glm::degrees(std::acos(std::clamp(glm::dot(glm::normalize(a), glm::normalize(b)), -1.0, 1.0)));
}

double angleDegrees(const glm::dquat& a, const glm::dquat& b) {
  return glm::degrees(2.0 * std::acos(std::min(1.0, std::fabs(glm::dot(glm::normalize(a), glm::normalize(b))))));
}

glm::dvec3 position(const JointTransforms& t, Joint j) { return glm::dvec3(t.positions[index(j)]); }

// ---------------------------------------------------------------------------------------------
// A synthetic studio skeleton, unlike ours in every way retargeting must absorb: its own joint
// names, centimetres, 1.84 m tall with other proportions, arms hanging straight down at rest
// (ours are an A-pose), a z-up file facing −y (Blender's convention; ours is y-up facing +z),
// 6 channels on every joint in orders that differ from joint to joint, and a spine joint we skip.
// Its motion: every rotation channel a sinusoid of its own, and the root walking 1 m forward.

struct StudioJoint {
  const char* name;
  int parent;
  glm::dvec3 offset;   // cm, in body axes (x left, y up, z forward); converted to file axes below
  const char* target;  // our joint in the map file, or nullptr
  bool end_site = false;
  glm::dvec3 end{0.0};
};

const StudioJoint kStudio[] = {
    {"pelvis", -1, {0, 102, 0}, "Hips"},
    {"spine_a", 0, {0, 10, -2}, "Spine"},
    {"spine_b", 1, {0, 12, 0}, nullptr},
    {"chest", 2, {0, 12, 1}, "Spine1"},
    {"neck_a", 3, {0, 20, 0}, "Neck"},
    {"head_a", 4, {0, 10, 2}, "Head", true, {0, 18, 0}},
    {"clavicle_l", 3, {3, 16, 0}, "LeftShoulder"},
    {"upperarm_l", 6, {15, 0, 0}, "LeftArm"},
    {"lowerarm_l", 7, {0, -30, 0}, "LeftForeArm"},
    {"hand_l", 8, {0, -26, 0}, "LeftHand", true, {0, -18, 0}},
    {"clavicle_r", 3, {-3, 16, 0}, "RightShoulder"},
    {"upperarm_r", 10, {-15, 0, 0}, "RightArm"},
    {"lowerarm_r", 11, {0, -30, 0}, "RightForeArm"},
    {"hand_r", 12, {0, -26, 0}, "RightHand", true, {0, -18, 0}},
    {"thigh_l", 0, {10, -6, 0}, "LeftUpLeg"},
    {"calf_l", 14, {0, -45, 0}, "LeftLeg"},
    {"foot_l", 15, {0, -44, 0}, "LeftFoot"},
    {"ball_l", 16, {0, -6, 14}, "LeftToeBase", true, {0, 0, 6}},
    {"thigh_r", 0, {-10, -6, 0}, "RightUpLeg"},
    {"calf_r", 18, {0, -45, 0}, "RightLeg"},
    {"foot_r", 19, {0, -44, 0}, "RightFoot"},
    {"ball_r", 20, {0, -6, 14}, "RightToeBase", true, {0, 0, 6}},
};
constexpr int kStudioJoints = sizeof(kStudio) / sizeof(kStudio[0]);
constexpr double kStudioLegCm = 45 + 44;
constexpr int kStudioFrames = 90;

const char* kOrders[] = {
    "Xposition Yposition Zposition Zrotation Xrotation Yrotation",
    "Xrotation Yrotation Zrotation Xposition Yposition Zposition",
    "Yrotation Xposition Zrotation Yposition Xrotation Zposition",
    "Zposition Yposition Xposition Yrotation Zrotation Xrotation",
};

// Body axes → file axes (z up, facing −y): (x, y, z) → (x, −z, y).
glm::dvec3 toFile(const glm::dvec3& v) { return glm::dvec3(v.x, -v.z, v.y); }
glm::dvec3 toBody(const glm::dvec3& v) { return glm::dvec3(v.x, v.z, -v.y); }
glm::dquat toBody(const glm::dquat& q) {
  const glm::dquat axes = glm::quat_cast(glm::dmat3(toFile({1, 0, 0}), toFile({0, 1, 0}), toFile({0, 0, 1})));
  return glm::conjugate(axes) * q * axes;
}

void writeStudioJoint(std::ostringstream& out, int j, int depth) {
  const StudioJoint& joint = kStudio[j];
  const std::string pad(depth * 2, ' ');
  const glm::dvec3 offset = toFile(joint.offset);
  out << pad << (joint.parent < 0 ? "ROOT " : "JOINT ") << joint.name << "\n" << pad << "{\n";
  out << pad << "  OFFSET " << offset.x << " " << offset.y << " " << offset.z << "\n";
  out << pad << "  CHANNELS 6 " << kOrders[j % 4] << "\n";
  for (int c = 0; c < kStudioJoints; ++c)
    if (kStudio[c].parent == j) writeStudioJoint(out, c, depth + 1);
  if (joint.end_site) {
    const glm::dvec3 end = toFile(joint.end);
    out << pad << "  End Site\n"
        << pad << "  {\n"
        << pad << "    OFFSET " << end.x << " " << end.y << " " << end.z << "\n"
        << pad << "  }\n";
  }
  out << pad << "}\n";
}

// The file order of the joints (depth first, as written) and the BVH text.
std::string studioBvh() {
  std::ostringstream out;
  out.precision(9);
  out << "HIERARCHY\n";
  writeStudioJoint(out, 0, 0);
  out << "MOTION\nFrames: " << kStudioFrames << "\nFrame Time: 0.0333333\n";
  // Joints in file order: a depth-first walk like the writer's.
  std::vector<int> order;
  std::vector<int> stack = {0};
  while (!stack.empty()) {
    const int j = stack.back();
    stack.pop_back();
    order.push_back(j);
    for (int c = kStudioJoints - 1; c >= 0; --c)
      if (kStudio[c].parent == j) stack.push_back(c);
  }
  for (int f = 0; f < kStudioFrames; ++f) {
    const double t = static_cast<double>(f) / kStudioFrames;
    for (const int j : order) {
      std::istringstream names(kOrders[j % 4]);
      const glm::dvec3 offset = toFile(kStudio[j].offset);
      for (int k = 0; k < 6; ++k) {
        std::string name;
        names >> name;
        const int axis = name[0] - 'X';
        double value;
        if (name.find("position") != std::string::npos) {
          value = offset[axis];
          if (j == 0) {
            // The root walks 1 m forward (−y in the file) while swaying and bobbing.
            const glm::dvec3 walk(5.0 * std::sin(2 * M_PI * t), -100.0 * t, 102.0 + 3.0 * std::sin(4 * M_PI * t));
            value = walk[axis];
          }
        } else {
          const double amplitude = j == 0 ? 20.0 : (j <= 5 ? 15.0 : 40.0);
          value = amplitude * std::sin(2 * M_PI * (1 + (j + axis) % 3) * t + 0.7 * j + 1.3 * axis + 0.4);
        }
        out << value << (k == 5 && j == order.back() ? "" : " ");
      }
    }
    out << "\n";
  }
  return out.str();
}

std::string studioMap() {
  std::string out = "# synthetic studio skeleton -> ours\n\n";
  for (const StudioJoint& joint : kStudio)
    if (joint.target) out += std::string(joint.name) + "\t" + joint.target + "   # driven\n";
  return out;
}

std::string tempFile(const std::string& name, const std::string& text) {
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("mocap-retarget-test-" + std::to_string(::getpid()) + "-" + name);
  std::ofstream(path, std::ios::binary) << text;
  return path.string();
}

double ourLegLength(const RestSkeleton& s) {
  double sum = 0;
  for (const auto& [hip, knee, ankle] : {std::tuple{Joint::LEFT_UP_LEG, Joint::LEFT_LEG, Joint::LEFT_FOOT},
                                         std::tuple{Joint::RIGHT_UP_LEG, Joint::RIGHT_LEG, Joint::RIGHT_FOOT}})
    sum += glm::length(s.joints[index(knee)] - s.joints[index(hip)]) +
           glm::length(s.joints[index(ankle)] - s.joints[index(knee)]);
  return sum / 2;
}

}  // namespace

// The 6-channel studio clip, through a joint-map file, with the placement left as the source
// has it: our bones point where the source's do, the root turns like the source's pelvis, joints
// whose source bone is rigid turn (twist included) like their source joint, and the hip-joint
// midpoint follows the source's scaled by the leg-length ratio.
START_TEST(test_studio_clip_through_a_joint_map) {
  const std::string bvh_path = tempFile("studio.bvh", studioBvh());
  const std::string map_path = tempFile("studio.map", studioMap());
  const Bvh bvh = readBvh(bvh_path);
  ck_assert(bvh.unit == LengthUnit::kCentimetre);
  ck_assert_int_eq(bvh.num_channels, 6 * kStudioJoints);

  // The reader follows the mixed channel orders: FK against the plain matrix product.
  for (int f = 0; f < bvh.num_frames; f += 17) {
    const BvhTransforms t = bvhForwardKinematics(bvh, f);
    std::vector<glm::dmat4> m(bvh.joints.size());
    for (std::size_t j = 0; j < bvh.joints.size(); ++j) {
      const BvhJoint& joint = bvh.joints[j];
      glm::dvec3 p = joint.offset;
      glm::dmat4 r(1.0);
      for (std::size_t k = 0; k < joint.channels.size(); ++k) {
        const double v = bvh.frame(f)[joint.first_channel + k];
        const int c = static_cast<int>(joint.channels[k]);
        if (c < 3)
          p[c] = v;
        else
          r = glm::rotate(r, glm::radians(v), glm::dvec3(c == 3, c == 4, c == 5));
      }
      const glm::dmat4 local = glm::translate(glm::dmat4(1.0), p) * r;
      m[j] = joint.parent < 0 ? local : m[joint.parent] * local;
      ck_assert(glm::length(t.positions[j] - glm::dvec3(m[j][3])) < 1e-6);
    }
  }

  const RestSkeleton skeleton = aPoseSkeleton();
  RetargetOptions options;
  options.face_forward = false;
  options.start_at_origin = false;
  const Motion motion = retarget(bvh, readJointMap(map_path), skeleton, options);
  ck_assert_int_eq(motion.poses.size(), kStudioFrames);
  ck_assert_int_eq(motion.first_source_frame, 0);
  ck_assert(motion.frame_time == bvh.frame_time);
  ck_assert_str_eq(motion.joint_map.c_str(), map_path.c_str());
  const double scale = ourLegLength(skeleton) / kStudioLegCm;  // mm per cm
  ck_assert_msg(std::fabs(motion.root_scale - scale) < 1e-6 * scale, "root scale %f, legs say %f", motion.root_scale,
                scale);

  const auto src = [&](const char* name) { return bvh.findJoint(name); };
  const struct {
    Joint from, to;
    const char *source_from, *source_to;
    bool rigid;  // the source pair is one bone, so our joint turns exactly like the source joint
  } bones[] = {
      {Joint::SPINE, Joint::SPINE1, "spine_a", "chest", false},  // across spine_b, which we skip
      {Joint::SPINE1, Joint::NECK, "chest", "neck_a", true},
      {Joint::NECK, Joint::HEAD, "neck_a", "head_a", true},  // across our Neck1, unmapped
      {Joint::LEFT_SHOULDER, Joint::LEFT_ARM, "clavicle_l", "upperarm_l", true},
      {Joint::LEFT_ARM, Joint::LEFT_FORE_ARM, "upperarm_l", "lowerarm_l", true},
      {Joint::LEFT_FORE_ARM, Joint::LEFT_HAND, "lowerarm_l", "hand_l", true},
      {Joint::RIGHT_ARM, Joint::RIGHT_FORE_ARM, "upperarm_r", "lowerarm_r", true},
      {Joint::RIGHT_FORE_ARM, Joint::RIGHT_HAND, "lowerarm_r", "hand_r", true},
      {Joint::LEFT_UP_LEG, Joint::LEFT_LEG, "thigh_l", "calf_l", true},
      {Joint::LEFT_LEG, Joint::LEFT_FOOT, "calf_l", "foot_l", true},
      {Joint::LEFT_FOOT, Joint::LEFT_TOE_BASE, "foot_l", "ball_l", true},
      {Joint::RIGHT_UP_LEG, Joint::RIGHT_LEG, "thigh_r", "calf_r", true},
      {Joint::RIGHT_LEG, Joint::RIGHT_FOOT, "calf_r", "foot_r", true},
  };
  const BvhTransforms source0 = bvhForwardKinematics(bvh, 0);
  const JointTransforms ours0 = forwardKinematics(skeleton, motion.poses[0]);
  double worst_direction = 0, worst_turn = 0, worst_root = 0, worst_path = 0;
  for (int f = 0; f < kStudioFrames; ++f) {
    const BvhTransforms source = bvhForwardKinematics(bvh, f);
    const JointTransforms ours = forwardKinematics(skeleton, motion.poses[f]);
    for (const auto& b : bones) {
      const glm::dvec3 want = toBody(source.positions[src(b.source_to)] - source.positions[src(b.source_from)]);
      worst_direction = std::max(worst_direction, angleDegrees(position(ours, b.to) - position(ours, b.from), want));
      if (!b.rigid) continue;
      // The rotation from the first frame to this one, ours against the source joint's.
      const glm::dquat our_turn =
          glm::dquat(ours.rotations[index(b.from)]) * glm::conjugate(glm::dquat(ours0.rotations[index(b.from)]));
      const glm::dquat source_turn =
          toBody(source.rotations[src(b.source_from)] * glm::conjugate(source0.rotations[src(b.source_from)]));
      worst_turn = std::max(worst_turn, angleDegrees(our_turn, source_turn));
    }
    worst_root =
        std::max(worst_root, angleDegrees(glm::dquat(motion.poses[f].rotations[0]), toBody(source.rotations[0])));
    const glm::dvec3 source_centre =
        toBody(0.5 * (source.positions[src("thigh_l")] + source.positions[src("thigh_r")]));
    const glm::dvec3 our_centre = 0.5 * (position(ours, Joint::LEFT_UP_LEG) + position(ours, Joint::RIGHT_UP_LEG));
    worst_path = std::max(worst_path, glm::length(our_centre - scale * source_centre));
  }
  ck_assert_msg(worst_direction < 1.0, "a bone is %.3f° off the source's direction", worst_direction);
  ck_assert_msg(worst_turn < 1.0, "a joint turns %.3f° differently from its source joint", worst_turn);
  ck_assert_msg(worst_root < 0.1, "the root's orientation is %.3f° off the pelvis's", worst_root);
  ck_assert_msg(worst_path < 1.0, "the hip midpoint is %.3f mm off the scaled source path", worst_path);
  // Our unmapped joints keep their rest pose relative to their parents.
  for (const Joint j : {Joint::LOWER_BACK, Joint::NECK1, Joint::LEFT_FINGER_BASE, Joint::LEFT_HAND_FINGER1})
    for (const Pose& pose : motion.poses)
      ck_assert(angleDegrees(glm::dquat(pose.rotations[index(j)]), glm::dquat(1, 0, 0, 0)) < 1e-3);

  // In the source's unit instead of by leg length: 10 mm per cm.
  options.scale_by_leg_length = false;
  ck_assert(std::fabs(retarget(bvh, readJointMap(map_path), skeleton, options).root_scale - 10.0) < 1e-9);

  // The default placement is the same motion turned about the vertical and shifted so that the
  // body faces +z and the hips start above the origin.
  const Motion placed = retarget(bvh, readJointMap(map_path), skeleton);
  const JointTransforms placed0 = forwardKinematics(skeleton, placed.poses[0]);
  const glm::dvec3 facing = glm::dquat(placed.poses[0].rotations[0]) * glm::dvec3(0, 0, 1);
  ck_assert(std::fabs(facing.x) < 1e-5 && facing.z > 0.0);
  const glm::dvec3 centre0 = 0.5 * (position(placed0, Joint::LEFT_UP_LEG) + position(placed0, Joint::RIGHT_UP_LEG));
  ck_assert(std::fabs(centre0.x) < 1e-3 && std::fabs(centre0.z) < 1e-3);
  const glm::dquat yaw =
      glm::dquat(placed.poses[0].rotations[0]) * glm::conjugate(glm::dquat(motion.poses[0].rotations[0]));
  const glm::dvec3 yaw_axis = glm::axis(yaw);
  ck_assert_msg(angleDegrees(yaw, glm::dquat(1, 0, 0, 0)) < 1e-3 || std::fabs(std::fabs(yaw_axis.y) - 1.0) < 1e-5,
                "the placement turns %.4f° about (%f %f %f)", angleDegrees(yaw, glm::dquat(1, 0, 0, 0)), yaw_axis.x,
                yaw_axis.y, yaw_axis.z);
  const glm::dvec3 moved0 = 0.5 * (position(ours0, Joint::LEFT_UP_LEG) + position(ours0, Joint::RIGHT_UP_LEG));
  for (int f = 0; f < kStudioFrames; f += 7) {
    const JointTransforms a = forwardKinematics(skeleton, motion.poses[f]);
    const JointTransforms b = forwardKinematics(skeleton, placed.poses[f]);
    for (int j = 0; j < kNumJoints; ++j) {
      glm::dvec3 expected = yaw * (glm::dvec3(a.positions[j]) - glm::dvec3(moved0.x, 0, moved0.z));
      ck_assert_msg(glm::length(glm::dvec3(b.positions[j]) - expected) < 0.5, "frame %d joint %d", f, j);
    }
  }
  std::filesystem::remove(bvh_path);
  std::filesystem::remove(map_path);
}
END_TEST

// Every shipped clip loads and retargets: finite, normalised poses; every main bone points, seen
// from the hips, where the source's does (all CMU files are y-up and face +z at rest, so no axis
// change); the feet stand on our floor.
START_TEST(test_every_shipped_clip_retargets) {
  const RestSkeleton skeleton = aPoseSkeleton();
  const std::vector<std::string> clips = mocap::test::shippedClips();
  ck_assert_int_ge(clips.size(), 16);
  const Joint pairs[][2] = {
      {Joint::SPINE1, Joint::NECK},
      {Joint::LEFT_ARM, Joint::LEFT_FORE_ARM},
      {Joint::LEFT_FORE_ARM, Joint::LEFT_HAND},
      {Joint::RIGHT_ARM, Joint::RIGHT_FORE_ARM},
      {Joint::RIGHT_FORE_ARM, Joint::RIGHT_HAND},
      {Joint::LEFT_UP_LEG, Joint::LEFT_LEG},
      {Joint::LEFT_LEG, Joint::LEFT_FOOT},
      {Joint::RIGHT_UP_LEG, Joint::RIGHT_LEG},
      {Joint::RIGHT_LEG, Joint::RIGHT_FOOT},
  };
  for (const std::string& path : clips) {
    const Bvh bvh = readBvh(path);
    const JointMap map = detectJointMap(bvh);
    const std::array<int, kNumJoints> src = resolveJointMap(map, bvh);
    const Motion motion = retarget(bvh, map, skeleton);
    ck_assert_int_eq(motion.poses.size(), bvh.num_frames - motion.first_source_frame);
    ck_assert(motion.duration() > 0.5);
    std::vector<double> lowest;
    double worst = 0;
    for (std::size_t i = 0; i < motion.poses.size(); ++i) {
      const Pose& pose = motion.poses[i];
      ck_assert_msg(std::isfinite(pose.root.x) && std::isfinite(pose.root.y) && std::isfinite(pose.root.z),
                    "%s pose %zu", path.c_str(), i);
      for (const glm::quat& q : pose.rotations)
        ck_assert_msg(std::isfinite(q.w) && std::fabs(glm::length(q) - 1.0f) < 1e-4f, "%s pose %zu", path.c_str(), i);
      const JointTransforms ours = forwardKinematics(skeleton, pose);
      lowest.push_back(
          std::min({ours.positions[index(Joint::LEFT_TOE_BASE)].y, ours.positions[index(Joint::RIGHT_TOE_BASE)].y,
                    ours.positions[index(Joint::LEFT_FOOT)].y, ours.positions[index(Joint::RIGHT_FOOT)].y}));
      if (i % 5) continue;
      const BvhTransforms source = bvhForwardKinematics(bvh, static_cast<int>(i) + motion.first_source_frame);
      const glm::dquat our_hips = glm::conjugate(glm::dquat(pose.rotations[0]));
      const glm::dquat source_hips = glm::conjugate(source.rotations[src[0]]);
      for (const auto& pair : pairs) {
        const glm::dvec3 ours_seen = our_hips * (position(ours, pair[1]) - position(ours, pair[0]));
        const glm::dvec3 source_seen =
            source_hips * (source.positions[src[index(pair[1])]] - source.positions[src[index(pair[0])]]);
        if (glm::length(source_seen) < 1e-9) continue;  // CMU's Spine1 and Neck coincide
        worst = std::max(worst, angleDegrees(ours_seen, source_seen));
      }
    }
    ck_assert_msg(worst < 1.0, "%s: a bone is %.2f° off the source's direction", path.c_str(), worst);
    std::sort(lowest.begin(), lowest.end());
    const double median = lowest[lowest.size() / 2];
    ck_assert_msg(median > -60 && median < 120, "%s: the feet are %.0f mm above our floor", path.c_str(), median);
  }
}
END_TEST

// cgspeed's calibration T-pose, kept on request, puts our A-pose arms out horizontally: the
// rest-pose difference is what direction-based retargeting absorbs.
START_TEST(test_tpose_frame_on_our_skeleton) {
  const RestSkeleton skeleton = aPoseSkeleton();
  MotionLoadOptions options;
  options.retarget.skip_reference_frame = false;
  const Motion kept = loadMotion(dataPath("motions/cmu/13_29.bvh"), skeleton, options);
  ck_assert_int_eq(kept.first_source_frame, 0);
  const Motion skipped = loadMotion(dataPath("motions/cmu/13_29.bvh"), skeleton);
  ck_assert_int_eq(skipped.first_source_frame, 1);
  ck_assert_int_eq(kept.poses.size(), skipped.poses.size() + 1);
  const JointTransforms t = forwardKinematics(skeleton, kept.poses[0]);
  for (const auto& [arm, hand, side] :
       {std::tuple{Joint::LEFT_ARM, Joint::LEFT_HAND, 1.0}, std::tuple{Joint::RIGHT_ARM, Joint::RIGHT_HAND, -1.0}}) {
    const glm::dvec3 d = glm::normalize(position(t, hand) - position(t, arm));
    ck_assert_msg(std::fabs(d.y) < std::sin(glm::radians(10.0)) && side * d.x > 0.97, "arm (%f %f %f)", d.x, d.y, d.z);
  }
  // The hands carry on straight from the forearms, as in the source (whose LeftHand →
  // LeftFingerBase bone has no length, so the hand's rest alignment, not a bone direction,
  // decides it); at rest ours are bent 30° at the wrist.
  for (const auto& [fore, hand, finger] :
       {std::tuple{Joint::LEFT_FORE_ARM, Joint::LEFT_HAND, Joint::LEFT_HAND_FINGER1},
        std::tuple{Joint::RIGHT_FORE_ARM, Joint::RIGHT_HAND, Joint::RIGHT_HAND_FINGER1}}) {
    const double wrist = angleDegrees(position(t, hand) - position(t, fore), position(t, finger) - position(t, hand));
    ck_assert_msg(wrist < 10.0, "the wrist is bent %.1f°", wrist);
  }
  // At rest our arms hang 45° down; a clip that keeps its rest pose must not be mistaken for one.
  const glm::dvec3 rest_arm = glm::normalize(
      glm::dvec3(skeleton.joints[index(Joint::LEFT_FORE_ARM)] - skeleton.joints[index(Joint::LEFT_ARM)]));
  ck_assert(rest_arm.y < -0.5);
  // Legs straight down, body upright.
  ck_assert(glm::normalize(position(t, Joint::LEFT_FOOT) - position(t, Joint::LEFT_UP_LEG)).y < -0.99);
  ck_assert(glm::normalize(position(t, Joint::HEAD) - position(t, Joint::HIPS)).y > 0.99);
}
END_TEST

START_TEST(test_load_errors) {
  const RestSkeleton skeleton = aPoseSkeleton();
  expectMotionError([&] { loadMotion("/nonexistent/clip.bvh", skeleton); }, "/nonexistent/clip.bvh", 0, "cannot open",
                    "missing BVH");
  // A joint map for another skeleton: its first source joint is not in the CMU file.
  const std::string map_path = tempFile("other.map", studioMap());
  MotionLoadOptions options;
  options.joint_map = map_path;
  expectMotionError([&] { loadMotion(dataPath("motions/cmu/13_29.bvh"), skeleton, options); }, map_path, 3,
                    "source joint 'pelvis' (for Hips) is not in", "map for another skeleton");
  // A map naming a joint we do not have.
  const std::string bad_path = tempFile("bad.map", "Hips Hips\nLeftUpLeg LeftThigh\n");
  options.joint_map = bad_path;
  expectMotionError([&] { loadMotion(dataPath("motions/cmu/13_29.bvh"), skeleton, options); }, bad_path, 2,
                    "'LeftThigh' is not one of our joints", "unknown target");
  std::filesystem::remove(map_path);
  std::filesystem::remove(bad_path);
}
END_TEST

static Suite* retarget_suite(void) {
  Suite* s = suite_create("retarget");
  TCase* tc = tcase_create("retarget");
  tcase_add_test(tc, test_studio_clip_through_a_joint_map);
  tcase_add_test(tc, test_every_shipped_clip_retargets);
  tcase_add_test(tc, test_tpose_frame_on_our_skeleton);
  tcase_add_test(tc, test_load_errors);
  suite_add_tcase(s, tc);
  return s;
}

MOCAP_CHECK_MAIN(retarget_suite)
