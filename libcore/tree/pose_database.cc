#include "pose_database.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "mocap/retarget.h"
#include "util/data_path.h"

namespace mocap {

namespace {

constexpr float kPi = 3.14159265358979f;
constexpr float kTwoPi = 2.0f * kPi;
const glm::vec3 kUp(0.0f, 1.0f, 0.0f);

// A small deterministic generator (splitmix64), so that a build gives the same tree with any
// standard library.
struct Random {
  std::uint64_t state;
  explicit Random(std::uint64_t seed) : state(seed * 0x9E3779B97F4A7C15ull + 1) {}
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  float uniform() { return static_cast<float>(next() >> 40) * (1.0f / 16777216.0f); }  // [0, 1)
  std::size_t below(std::size_t n) { return static_cast<std::size_t>(next() % n); }
};

glm::quat rotationBetween(const glm::vec3& a, const glm::vec3& b) {
  const glm::vec3 u = glm::normalize(a), v = glm::normalize(b);
  const float d = glm::dot(u, v);
  if (d < -1.0f + 1e-6f) {
    glm::vec3 axis = glm::cross(u, glm::vec3(1, 0, 0));
    if (glm::dot(axis, axis) < 1e-6f) axis = glm::cross(u, glm::vec3(0, 1, 0));
    axis = glm::normalize(axis);
    return glm::quat(0.0f, axis.x, axis.y, axis.z);
  }
  const glm::vec3 c = glm::cross(u, v);
  return glm::normalize(glm::quat(1.0f + d, c.x, c.y, c.z));
}

glm::vec3 restBone(const RestSkeleton& s, Joint from, Joint to) {
  return glm::normalize(s.joints[index(to)] - s.joints[index(from)]);
}

// ---------------------------------------------------------------------------------------------
// Sweeps (docs/tree.md, "Sweeps"): poses built on a neutral stance for what the game's moves
// (DESIGN.md §1.8) and pointing need and the clips may lack.

constexpr float deg(float d) { return d * kPi / 180.0f; }

// An arm as the chest's frame sees it: the upper arm's direction by elevation above the
// horizontal and azimuth from the side (0: straight out sideways, 90°: forward, negative:
// behind), the elbow bent by `flex` towards `bend` (forward or up, perpendicular to the upper arm).
struct ArmPose {
  float elevation = -75.0f, azimuth = 10.0f, flex = 15.0f;
  bool bend_up = false;
};

constexpr ArmPose kArmNeutral{-75.0f, 10.0f, 15.0f, false};
constexpr ArmPose kArmForward{0.0f, 90.0f, 0.0f, false};
constexpr ArmPose kArmUp{80.0f, 20.0f, 0.0f, false};
constexpr ArmPose kArmSide{0.0f, 0.0f, 0.0f, false};
constexpr ArmPose kArmChest{0.0f, 30.0f, 130.0f, false};  // the end of "transfigure"
constexpr ArmPose kArmStates[] = {kArmNeutral, kArmForward, kArmUp, kArmSide, kArmChest};

void setArm(const RestSkeleton& s, bool left, const ArmPose& arm, PoseConfig& c) {
  const float side = left ? 1.0f : -1.0f;
  const float el = deg(arm.elevation), az = deg(arm.azimuth);
  const glm::vec3 upper(side * std::cos(el) * std::cos(az), std::sin(el), std::cos(el) * std::sin(az));
  glm::vec3 hint = arm.bend_up ? kUp : glm::vec3(0, 0, 1);
  if (std::fabs(glm::dot(hint, upper)) > 0.95f) hint = arm.bend_up ? glm::vec3(0, 0, 1) : kUp;
  const glm::vec3 bend = glm::normalize(hint - glm::dot(hint, upper) * upper);
  const glm::vec3 fore = std::cos(deg(arm.flex)) * upper + std::sin(deg(arm.flex)) * bend;

  const Joint arm_joint = left ? Joint::LEFT_ARM : Joint::RIGHT_ARM;
  const Joint fore_joint = left ? Joint::LEFT_FORE_ARM : Joint::RIGHT_FORE_ARM;
  const Joint hand_joint = left ? Joint::LEFT_HAND : Joint::RIGHT_HAND;
  // The shoulder joints stay at rest, so the upper arm's local rotation is its rotation in the
  // chest's frame; the forearm turns from where the upper arm carried it (keeping its twist).
  const glm::quat upper_rot = rotationBetween(restBone(s, arm_joint, fore_joint), upper);
  const glm::quat fore_world =
      rotationBetween(upper_rot * restBone(s, fore_joint, hand_joint), fore) * upper_rot;
  c.rotations[index(arm_joint)] = upper_rot;
  c.rotations[index(fore_joint)] = glm::normalize(glm::inverse(upper_rot) * fore_world);
}

// Legs: each thigh turned forward by `flex` (about x) and outward by `spread` (about z), the
// shin back by `knee` relative to the vertical, the foot kept flat.
struct LegPose {
  float flex = 0.0f, spread = 0.0f, knee = 0.0f;
};

void setLeg(bool left, const LegPose& leg, PoseConfig& c) {
  const float side = left ? 1.0f : -1.0f;
  const glm::quat thigh = glm::angleAxis(deg(side * leg.spread), glm::vec3(0, 0, 1)) *
                          glm::angleAxis(deg(-leg.flex), glm::vec3(1, 0, 0));
  const glm::quat shin = glm::angleAxis(deg(leg.knee), glm::vec3(1, 0, 0)) *
                         glm::angleAxis(deg(side * leg.spread), glm::vec3(0, 0, 1));
  c.rotations[index(left ? Joint::LEFT_UP_LEG : Joint::RIGHT_UP_LEG)] = thigh;
  c.rotations[index(left ? Joint::LEFT_LEG : Joint::RIGHT_LEG)] = glm::normalize(glm::inverse(thigh) * shin);
  c.rotations[index(left ? Joint::LEFT_FOOT : Joint::RIGHT_FOOT)] = glm::inverse(shin);
}

// Stands the configuration on the ground: the root's height such that the lowest foot joint is
// as high as at rest.
void standOnGround(const RestSkeleton& s, PoseConfig& c) {
  const Joint feet[] = {Joint::LEFT_FOOT, Joint::LEFT_TOE_BASE, Joint::RIGHT_FOOT, Joint::RIGHT_TOE_BASE};
  Pose pose = toPose(c, 0.0f);
  pose.root.y = s.joints[0].y;
  const JointTransforms t = forwardKinematics(s, pose);
  float rest_low = 1e9f, low = 1e9f;
  for (const Joint f : feet) {
    rest_low = std::min(rest_low, s.joints[index(f)].y);
    low = std::min(low, t.positions[index(f)].y);
  }
  c.height = s.joints[0].y - (low - rest_low);
}

PoseConfig stance(const RestSkeleton& s, const ArmPose& left, const ArmPose& right,
                  const LegPose& left_leg = {}, const LegPose& right_leg = {}, float lean = 0.0f) {
  PoseConfig c;
  c.rotations[index(Joint::LOWER_BACK)] = glm::angleAxis(deg(lean), glm::vec3(1, 0, 0));
  setArm(s, true, left, c);
  setArm(s, false, right, c);
  setLeg(true, left_leg, c);
  setLeg(false, right_leg, c);
  standOnGround(s, c);
  return c;
}

}  // namespace

std::vector<PoseConfig> sweepConfigs(const RestSkeleton& s) {
  std::vector<PoseConfig> out;
  // A grid of one arm's poses: upper-arm directions, elbow bends forward and up.
  std::vector<ArmPose> grid;
  for (const float el : {-70.0f, -45.0f, -20.0f, 0.0f, 20.0f, 45.0f, 70.0f, 90.0f})
    for (const float az : {-30.0f, 0.0f, 30.0f, 60.0f, 90.0f, 120.0f}) {
      if (el == 90.0f && az != 0.0f) continue;  // straight up: one direction
      grid.push_back({el, az, 0.0f, false});
      for (const float flex : {45.0f, 90.0f, 135.0f})
        for (const bool up : {false, true}) grid.push_back({el, az, flex, up});
    }
  // 1. One arm anywhere, the other at rest (the mirror images give the other arm): pointing,
  //    swings, raises.
  for (const ArmPose& a : grid) out.push_back(stance(s, a, kArmNeutral));
  // 2. Both arms alike: raise both arms to the sides, forward, up (moves 1 and 5).
  for (const ArmPose& a : grid) out.push_back(stance(s, a, a));
  // 3. The two arms independently, on a coarse grid.
  std::vector<ArmPose> coarse;
  for (const float el : {-70.0f, 0.0f, 45.0f, 90.0f})
    for (const float az : {0.0f, 90.0f}) {
      if (el == 90.0f && az != 0.0f) continue;
      coarse.push_back({el, az, 0.0f, false});
      coarse.push_back({el, az, 90.0f, false});
    }
  for (const ArmPose& a : coarse)
    for (const ArmPose& b : coarse) out.push_back(stance(s, a, b));
  // 4. Pointing: a straight arm on a finer grid in front of the body.
  for (float el = -30.0f; el <= 60.0f; el += 15.0f)
    for (float az = 0.0f; az <= 120.0f; az += 15.0f) out.push_back(stance(s, {el, az, 0.0f, false}, kArmNeutral));
  // 5. Swinging the arm upward in front (move 4), finely in elevation.
  for (float el = -75.0f; el <= 90.0f; el += 15.0f)
    for (const float az : {60.0f, 75.0f, 90.0f})
      for (const float flex : {0.0f, 30.0f}) out.push_back(stance(s, {el, az, flex, false}, kArmNeutral));
  // 6. Transfigure (move 1): both arms out to the sides with the forearms folding onto the chest.
  for (const float el : {-10.0f, 0.0f, 10.0f})
    for (const float az : {0.0f, 20.0f, 40.0f, 60.0f})
      for (const float flex : {90.0f, 110.0f, 130.0f, 150.0f}) {
        const ArmPose a{el, az, flex, false};
        out.push_back(stance(s, a, a));
      }
  // 7. Crouches (move 2), the torso leaning forward to balance, with the arms in each state.
  for (const float depth : {15.0f, 30.0f, 45.0f, 60.0f, 75.0f, 90.0f})
    for (const ArmPose& a : kArmStates) {
      const LegPose leg{depth, 5.0f, 0.7f * depth};
      out.push_back(stance(s, a, a, leg, leg, 0.35f * depth));
    }
  // 8. Sideways steps (move 3): legs apart, one or both, with the arms in each state.
  const std::pair<float, float> steps[] = {{10, 0}, {20, 0}, {30, 0}, {15, 15}, {25, 10}, {30, 15}};
  for (const auto& [l, r] : steps)
    for (const ArmPose& a : kArmStates) out.push_back(stance(s, a, a, {0.0f, l, 0.0f}, {0.0f, r, 0.0f}));
  return out;
}

float headingOf(const glm::quat& q) {
  // The twist about y of a swing–twist decomposition: the projection (w, 0, y, 0).
  if (std::fabs(q.w) < 1e-9f && std::fabs(q.y) < 1e-9f) return 0.0f;
  float h = 2.0f * std::atan2(q.y, q.w);
  h = std::fmod(h, kTwoPi);
  if (h < 0.0f) h += kTwoPi;
  return h;
}

PoseConfig toConfig(const Pose& pose, float* heading) {
  PoseConfig c;
  c.height = pose.root.y;
  c.rotations = pose.rotations;
  const float h = headingOf(pose.rotations[0]);
  c.rotations[0] = glm::normalize(glm::angleAxis(-h, kUp) * pose.rotations[0]);
  if (heading) *heading = h;
  return c;
}

Pose toPose(const PoseConfig& config, float heading) {
  Pose p;
  p.root = glm::vec3(0.0f, config.height, 0.0f);
  p.rotations = config.rotations;
  p.rotations[0] = glm::normalize(glm::angleAxis(heading, kUp) * config.rotations[0]);
  return p;
}

int mirrorJoint(int j) {
  const int left_arm = index(Joint::LEFT_SHOULDER), right_arm = index(Joint::RIGHT_SHOULDER);
  const int left_leg = index(Joint::LEFT_UP_LEG), right_leg = index(Joint::RIGHT_UP_LEG);
  if (j >= left_arm && j < right_arm) return j + (right_arm - left_arm);
  if (j >= right_arm && j < left_leg) return j - (right_arm - left_arm);
  if (j >= left_leg && j < right_leg) return j + (right_leg - left_leg);
  if (j >= right_leg) return j - (right_leg - left_leg);
  return j;
}

BodyPart mirrorPart(BodyPart p) {
  switch (p) {
    case BodyPart::LEFT_UPPER_ARM: return BodyPart::RIGHT_UPPER_ARM;
    case BodyPart::LEFT_LOWER_ARM: return BodyPart::RIGHT_LOWER_ARM;
    case BodyPart::LEFT_HAND: return BodyPart::RIGHT_HAND;
    case BodyPart::RIGHT_UPPER_ARM: return BodyPart::LEFT_UPPER_ARM;
    case BodyPart::RIGHT_LOWER_ARM: return BodyPart::LEFT_LOWER_ARM;
    case BodyPart::RIGHT_HAND: return BodyPart::LEFT_HAND;
    case BodyPart::LEFT_THIGH: return BodyPart::RIGHT_THIGH;
    case BodyPart::LEFT_SHIN: return BodyPart::RIGHT_SHIN;
    case BodyPart::LEFT_FOOT: return BodyPart::RIGHT_FOOT;
    case BodyPart::RIGHT_THIGH: return BodyPart::LEFT_THIGH;
    case BodyPart::RIGHT_SHIN: return BodyPart::LEFT_SHIN;
    case BodyPart::RIGHT_FOOT: return BodyPart::LEFT_FOOT;
    default: return p;
  }
}

Pose mirrorPose(const Pose& pose) {
  Pose out;
  out.root = glm::vec3(-pose.root.x, pose.root.y, pose.root.z);
  for (int j = 0; j < kNumJoints; ++j) out.rotations[j] = mirrorRotation(pose.rotations[mirrorJoint(j)]);
  return out;
}

PoseConfig mirrorConfig(const PoseConfig& config) {
  PoseConfig out;
  out.height = config.height;
  for (int j = 0; j < kNumJoints; ++j) out.rotations[j] = mirrorRotation(config.rotations[mirrorJoint(j)]);
  return out;
}

const std::vector<int>& dedupJoints() {
  static const std::vector<int> joints = [] {
    std::vector<int> out;
    for (int j = 0; j < kNumJoints; ++j) {
      const Joint joint = static_cast<Joint>(j);
      if (joint == Joint::LEFT_FINGER_BASE || joint == Joint::LEFT_HAND_FINGER1 ||
          joint == Joint::RIGHT_FINGER_BASE || joint == Joint::RIGHT_HAND_FINGER1 ||
          joint == Joint::LEFT_TOE_BASE || joint == Joint::RIGHT_TOE_BASE)
        continue;
      out.push_back(j);
    }
    return out;
  }();
  return joints;
}

float maxJointAngle(const PoseConfig& a, const PoseConfig& b) {
  float worst = 0.0f;
  for (const int j : dedupJoints()) {
    const float d = std::min(1.0f, std::fabs(glm::dot(a.rotations[j], b.rotations[j])));
    worst = std::max(worst, 2.0f * std::acos(d));
  }
  return worst;
}

std::vector<std::string> bundledMotionNames() {
  return {"01_01", "01_03", "02_02_daz", "03_03_daz", "10_01", "12_03", "131_01", "131_02",
          "131_03", "13_29", "13_32", "13_39", "13_40", "13_41", "13_42", "cmuGolf"};
}

std::vector<std::string> heldOutMotionNames() { return {"01_01", "cmuGolf", "12_03", "13_42"}; }

std::string bundledMotionPath(const std::string& name) { return dataPath("motions/cmu/" + name + ".bvh"); }

bool PoseDatabaseOptions::Check(std::string* why) const {
  auto fail = [&](const char* what) {
    if (why) *why = what;
    return false;
  };
  if (poses < 1) return fail("the number of poses must be at least 1");
  if (!(dedup_angle_deg >= 0.0f && dedup_angle_deg <= 180.0f)) return fail("the duplicate angle must be in [0, 180] degrees");
  if (!(dedup_height_mm >= 0.0f && std::isfinite(dedup_height_mm))) return fail("the duplicate height must be finite and non-negative");
  return true;
}

namespace {

// The paper's duplicate rule (DESIGN.md §1.3) as a greedy pass: a candidate is dropped when
// some kept configuration — or, with mirroring, its mirror image — is within the threshold in
// every compared joint angle and in height. Comparing |q·q'| with cos(θ/2) is the angle test
// without an acos; a pair usually differs in its first few joints, so the loop exits early.
class Deduplicator {
 public:
  Deduplicator(float angle_rad, float height_mm, bool mirror)
      : cos_half_(std::cos(0.5f * angle_rad)), height_(height_mm), mirror_(mirror) {}

  bool add(const PoseConfig& c) {
    for (const Key& k : keys_)
      if (close(c, k)) return false;
    keys_.push_back(key(c));
    if (mirror_) keys_.push_back(key(mirrorConfig(c)));
    return true;
  }

 private:
  struct Key {
    float height;
    std::vector<glm::quat> q;
  };
  Key key(const PoseConfig& c) const {
    Key k{c.height, {}};
    for (const int j : dedupJoints()) k.q.push_back(c.rotations[j]);
    return k;
  }
  bool close(const PoseConfig& c, const Key& k) const {
    if (std::fabs(c.height - k.height) > height_) return false;
    const std::vector<int>& joints = dedupJoints();
    for (std::size_t i = 0; i < joints.size(); ++i)
      if (std::fabs(glm::dot(c.rotations[joints[i]], k.q[i])) < cos_half_) return false;
    return true;
  }

  float cos_half_, height_;
  bool mirror_;
  std::vector<Key> keys_;
};

}  // namespace

PoseDatabase buildPoseDatabase(const RestSkeleton& skeleton, const PoseDatabaseOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw std::invalid_argument("pose database: " + why);
  std::vector<std::string> paths = options.motions;
  if (paths.empty()) {
    const std::vector<std::string> held = heldOutMotionNames();
    for (const std::string& name : bundledMotionNames())
      if (std::find(held.begin(), held.end(), name) == held.end()) paths.push_back(bundledMotionPath(name));
  }

  PoseDatabase db;
  db.mirrored = options.mirror;
  Deduplicator dedup(deg(options.dedup_angle_deg), options.dedup_height_mm, options.mirror);
  for (const std::string& path : paths) {
    const Motion motion = loadMotion(path, skeleton);
    db.motions.push_back(motion.name);
    for (const Pose& pose : motion.poses) {
      ++db.clip_frames;
      PoseConfig c = toConfig(pose);
      if (dedup.add(c)) {
        db.configs.push_back(c);
        db.config_sources.push_back(PoseDatabase::Source::kClip);
      }
    }
  }
  db.clip_configs = db.configs.size();
  if (options.sweeps) {
    const std::vector<PoseConfig> sweeps = sweepConfigs(skeleton);
    db.sweep_candidates = sweeps.size();
    for (const PoseConfig& c : sweeps)
      if (dedup.add(c)) {
        db.configs.push_back(c);
        db.config_sources.push_back(PoseDatabase::Source::kSweep);
      }
  }
  db.sweep_configs = db.configs.size() - db.clip_configs;
  if (db.configs.empty()) throw std::invalid_argument("pose database: the motions give no poses");

  // Headings: each configuration at K or K + 1 headings evenly spaced round the vertical, from
  // a random phase of its own, so that together they cover every heading densely.
  Random random(options.seed);
  const std::size_t wanted = options.mirror ? (static_cast<std::size_t>(options.poses) + 1) / 2
                                            : static_cast<std::size_t>(options.poses);
  const std::size_t m = db.configs.size();
  if (wanted < m) {
    // Fewer poses than configurations: a random subset, one heading each (configurations
    // renumbered so that the table holds only those used).
    std::vector<std::size_t> order(m);
    for (std::size_t i = 0; i < m; ++i) order[i] = i;
    for (std::size_t i = 0; i < wanted; ++i) std::swap(order[i], order[i + random.below(m - i)]);
    order.resize(wanted);
    std::sort(order.begin(), order.end());
    std::vector<PoseConfig> configs;
    std::vector<PoseDatabase::Source> sources;
    std::size_t clip = 0;
    for (const std::size_t i : order) {
      configs.push_back(db.configs[i]);
      sources.push_back(db.config_sources[i]);
      if (db.config_sources[i] == PoseDatabase::Source::kClip) ++clip;
    }
    db.configs = std::move(configs);
    db.config_sources = std::move(sources);
    db.clip_configs = clip;
    db.sweep_configs = wanted - clip;
    for (std::uint32_t i = 0; i < wanted; ++i) db.poses.push_back({i, kTwoPi * random.uniform()});
    return db;
  }
  const std::size_t per = wanted / m, extra = wanted % m;
  // Which configurations get the extra heading: a random choice.
  std::vector<char> more(m, 0);
  {
    std::vector<std::size_t> order(m);
    for (std::size_t i = 0; i < m; ++i) order[i] = i;
    for (std::size_t i = 0; i < extra; ++i) {
      std::swap(order[i], order[i + random.below(m - i)]);
      more[order[i]] = 1;
    }
  }
  db.poses.reserve(wanted);
  for (std::uint32_t i = 0; i < m; ++i) {
    const std::size_t k = per + static_cast<std::size_t>(more[i]);
    const float phase = random.uniform() * kTwoPi / static_cast<float>(k);
    for (std::size_t h = 0; h < k; ++h)
      db.poses.push_back({i, phase + kTwoPi * static_cast<float>(h) / static_cast<float>(k)});
  }
  return db;
}

}  // namespace mocap
