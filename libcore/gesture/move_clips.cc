#include "move_clips.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <glm/gtc/quaternion.hpp>

#include "mocap/bvh_writer.h"

namespace mocap {

namespace {

constexpr double kTwoPi = 6.283185307179586;
constexpr int kLeft = 0, kRight = 1;

// The relaxed stance: each ankle this much nearer the middle than in the rest skeleton, whose
// feet stand a little wide for a person at ease.
constexpr float kStanceNarrowing = 40.0f;
// Raising an arm above the shoulder lifts its collarbone too, up to this many degrees.
constexpr float kCollarboneLift = 14.0f;
// Knees point forward and a little out, over the toes.
constexpr float kKneeOutward = 0.15f;

// The idle sway: a person standing shifts their weight, breathes and turns a little, slowly.
struct Sway {
  double hz, phase;
  float amplitude;
};
constexpr Sway kSwayHipsX{0.31, 0.4, 6.0f};       // mm
constexpr Sway kSwayPelvisRoll{0.31, 3.5, 0.8f};  // degrees, against the hips' shift
// No turn at the start: retargeting faces a clip's first frame forward (retarget.h), which
// would turn the whole clip by it. The roll is not 0 there, so the first frame is not taken
// for a calibration pose (all root rotation channels 0) either.
constexpr Sway kSwayPelvisYaw{0.19, 0.0, 0.6f};
constexpr Sway kSwaySpineYaw{0.23, 1.1, 1.2f};
constexpr Sway kSwayBreath{0.25, 0.0, 0.6f};  // spine pitch
constexpr Sway kSwayHead{0.17, 2.0, 1.5f};

float sway(const Sway& s, double t) {
  return s.amplitude * static_cast<float>(std::sin(kTwoPi * s.hz * t + s.phase));
}

const glm::vec3 kX(1, 0, 0), kY(0, 1, 0), kZ(0, 0, 1);

glm::quat turn(float degrees, const glm::vec3& axis) { return glm::angleAxis(glm::radians(degrees), axis); }

// The body-frame rotation of yaw (left), pitch (forward) and roll (leaning left), applied in
// that order from the outside in.
glm::quat yawPitchRoll(float yaw, float pitch, float roll) {
  // Pitching about +x tips +y towards +z (forward); rolling about +z tips +y towards −x (the
  // person's right), so leaning left is a negative turn about z.
  return turn(yaw, kY) * turn(pitch, kX) * turn(-roll, kZ);
}

// ---- interpolation

// The key poses as flat channels, and back. Directions are interpolated as vectors and
// renormalised, which is smooth for the angles between keys used here (under 120°).
constexpr int kChannels = 3 + 7 + 2 * 7 + 2 * 3;

std::array<float, kChannels> toChannels(const KeyPose& p) {
  std::array<float, kChannels> c{};
  int i = 0;
  auto put3 = [&](const glm::vec3& v) {
    c[i++] = v.x;
    c[i++] = v.y;
    c[i++] = v.z;
  };
  put3(p.hips);
  for (float v :
       {p.pelvis_pitch, p.pelvis_yaw, p.pelvis_roll, p.spine_pitch, p.spine_yaw, p.spine_roll, p.head_pitch})
    c[i++] = v;
  for (const ArmKey& a : p.arms) {
    put3(a.direction);
    c[i++] = a.reach;
    put3(a.elbow);
  }
  for (const glm::vec3& f : p.feet) put3(f);
  return c;
}

KeyPose fromChannels(const std::array<float, kChannels>& c) {
  KeyPose p;
  int i = 0;
  auto get3 = [&]() {
    const glm::vec3 v(c[i], c[i + 1], c[i + 2]);
    i += 3;
    return v;
  };
  p.hips = get3();
  for (float* v : {&p.pelvis_pitch, &p.pelvis_yaw, &p.pelvis_roll, &p.spine_pitch, &p.spine_yaw,
                   &p.spine_roll, &p.head_pitch})
    *v = c[i++];
  for (ArmKey& a : p.arms) {
    a.direction = get3();
    a.reach = c[i++];
    a.elbow = get3();
  }
  for (glm::vec3& f : p.feet) f = get3();
  return p;
}

// Monotone cubic Hermite interpolation (Fritsch–Carlson, with Fritsch–Butland tangents): the
// curve passes through every key, never overshoots between two of them, and comes to rest at
// the first and last key and wherever a channel turns or holds.
class MonotoneCurve {
 public:
  MonotoneCurve(std::vector<double> t, std::vector<float> y)
      : t_(std::move(t)), y_(std::move(y)), m_(t_.size(), 0.0) {
    const size_t n = t_.size();
    for (size_t k = 1; k + 1 < n; ++k) {
      const double h0 = t_[k] - t_[k - 1], h1 = t_[k + 1] - t_[k];
      const double d0 = (y_[k] - y_[k - 1]) / h0, d1 = (y_[k + 1] - y_[k]) / h1;
      if (d0 * d1 <= 0.0) continue;
      const double w0 = 2.0 * h1 + h0, w1 = h1 + 2.0 * h0;
      m_[k] = (w0 + w1) / (w0 / d0 + w1 / d1);
    }
  }

  float operator()(double t) const {
    if (t <= t_.front()) return y_.front();
    if (t >= t_.back()) return y_.back();
    const size_t k = static_cast<size_t>(std::upper_bound(t_.begin(), t_.end(), t) - t_.begin()) - 1;
    const double h = t_[k + 1] - t_[k], s = (t - t_[k]) / h;
    const double s2 = s * s, s3 = s2 * s;
    return static_cast<float>((2 * s3 - 3 * s2 + 1) * y_[k] + (s3 - 2 * s2 + s) * h * m_[k] +
                              (-2 * s3 + 3 * s2) * y_[k + 1] + (s3 - s2) * h * m_[k + 1]);
  }

 private:
  std::vector<double> t_;
  std::vector<float> y_;
  std::vector<double> m_;
};

// ---- kinematics

// The rotation taking bone direction d0 to d1 and the bend-plane normal n0 to n1 (each normal
// made perpendicular to its bone first): a bone's full orientation, twist included.
glm::quat alignBone(const glm::vec3& d0, const glm::vec3& n0, const glm::vec3& d1, const glm::vec3& n1) {
  auto basis = [](const glm::vec3& d, const glm::vec3& n) {
    const glm::vec3 e1 = glm::normalize(d);
    const glm::vec3 e2 = glm::normalize(n - glm::dot(n, e1) * e1);
    return glm::mat3(e1, e2, glm::cross(e1, e2));
  };
  return glm::normalize(glm::quat_cast(basis(d1, n1) * glm::transpose(basis(d0, n0))));
}

// A unit vector perpendicular to the unit vector u.
glm::vec3 anyPerpendicular(const glm::vec3& u) {
  const glm::vec3 other = std::abs(u.x) < 0.9f ? kX : kY;
  return glm::normalize(glm::cross(u, other));
}

struct TwoBone {
  glm::vec3 upper, lower;  // unit directions of the two bones
  glm::vec3 normal;        // of their plane, upper × lower when bent: (pole × reach direction)
};

// Two-bone inverse kinematics: from `root`, bones of lengths l1 and l2 reaching for `target`
// (clamped to what they can reach), the middle joint towards `pole`.
TwoBone solveTwoBone(const glm::vec3& root, const glm::vec3& target, float l1, float l2,
                     const glm::vec3& pole) {
  const glm::vec3 to = target - root;
  float d = glm::length(to);
  const glm::vec3 u = d > 1e-3f ? to / d : glm::normalize(-pole);
  d = std::clamp(d, std::abs(l1 - l2) + 1e-3f * (l1 + l2), 0.9995f * (l1 + l2));
  glm::vec3 w = pole - glm::dot(pole, u) * u;
  w = glm::length(w) > 1e-4f ? glm::normalize(w) : anyPerpendicular(u);
  const float cos_a = std::clamp((l1 * l1 + d * d - l2 * l2) / (2.0f * l1 * d), -1.0f, 1.0f);
  const float sin_a = std::sqrt(1.0f - cos_a * cos_a);
  const glm::vec3 middle = root + l1 * (cos_a * u + sin_a * w);
  const glm::vec3 end = root + d * u;
  return {glm::normalize(middle - root), glm::normalize(end - middle), glm::normalize(glm::cross(w, u))};
}

// Builds a pose joint by joint, parents first, from world rotations: positions follow by
// forward kinematics (pose.h) as the rotations are set.
class PoseBuilder {
 public:
  explicit PoseBuilder(const RestSkeleton& s) : rest_(s.joints) {}

  const glm::vec3& position(Joint j) const { return positions_[index(j)]; }
  const glm::quat& rotation(Joint j) const { return world_[index(j)]; }
  glm::vec3 restBone(Joint from, Joint to) const { return rest_[index(to)] - rest_[index(from)]; }

  void setRoot(const glm::vec3& position, const glm::quat& rotation) {
    positions_[0] = position;
    world_[0] = rotation;
  }
  // Sets joint j's world rotation; its parent must be set.
  void setWorld(Joint j, const glm::quat& rotation) {
    const int p = kJointParents[index(j)];
    positions_[index(j)] = positions_[p] + world_[p] * (rest_[index(j)] - rest_[p]);
    world_[index(j)] = rotation;
  }
  void setLocal(Joint j, const glm::quat& local) { setWorld(j, world_[kJointParents[index(j)]] * local); }

  Pose pose() const {
    Pose p;
    p.root = positions_[0];
    p.rotations[0] = world_[0];
    for (int j = 1; j < kNumJoints; ++j)
      p.rotations[j] = glm::normalize(glm::inverse(world_[kJointParents[j]]) * world_[j]);
    return p;
  }

 private:
  std::array<glm::vec3, kNumJoints> rest_;
  std::array<glm::vec3, kNumJoints> positions_{};
  std::array<glm::quat, kNumJoints> world_;
};

struct Limb {
  Joint root, middle, end;
};
constexpr Limb kArms[2] = {{Joint::LEFT_ARM, Joint::LEFT_FORE_ARM, Joint::LEFT_HAND},
                           {Joint::RIGHT_ARM, Joint::RIGHT_FORE_ARM, Joint::RIGHT_HAND}};
constexpr Limb kLegs[2] = {{Joint::LEFT_UP_LEG, Joint::LEFT_LEG, Joint::LEFT_FOOT},
                           {Joint::RIGHT_UP_LEG, Joint::RIGHT_LEG, Joint::RIGHT_FOOT}};

// Sets the limb's two bones from a solved two-bone chain; `rest_normal` is the rest pose's
// bend-plane normal in the same convention.
void setLimb(PoseBuilder& b, const Limb& limb, const TwoBone& solved, const glm::vec3& rest_normal) {
  b.setWorld(limb.root,
             alignBone(b.restBone(limb.root, limb.middle), rest_normal, solved.upper, solved.normal));
  b.setWorld(limb.middle,
             alignBone(b.restBone(limb.middle, limb.end), rest_normal, solved.lower, solved.normal));
}

Pose buildPose(const RestSkeleton& skeleton, const KeyPose& key) {
  PoseBuilder b(skeleton);
  const auto& rest = skeleton.joints;
  const glm::quat pelvis = yawPitchRoll(key.pelvis_yaw, key.pelvis_pitch, key.pelvis_roll);
  b.setRoot(rest[index(Joint::HIPS)] + key.hips, pelvis);

  const glm::quat spine_step = yawPitchRoll(key.spine_yaw / 3, key.spine_pitch / 3, key.spine_roll / 3);
  for (Joint j : {Joint::LOWER_BACK, Joint::SPINE, Joint::SPINE1}) b.setLocal(j, spine_step);
  b.setLocal(Joint::NECK, turn(0.5f * key.head_pitch, kX));
  b.setLocal(Joint::NECK1, turn(0.3f * key.head_pitch, kX));
  b.setLocal(Joint::HEAD, turn(0.2f * key.head_pitch, kX));

  const glm::quat chest = b.rotation(Joint::SPINE1);
  constexpr Joint kCollarbones[2] = {Joint::LEFT_SHOULDER, Joint::RIGHT_SHOULDER};
  for (int side : {kLeft, kRight}) {
    const ArmKey& arm = key.arms[side];
    const glm::vec3 mirror(side == kLeft ? 1.0f : -1.0f, 1.0f, 1.0f);
    const glm::vec3 direction = glm::normalize(arm.direction);
    // The collarbone's outer end rises with the arm: a turn about forward, outward end up.
    const float lift = kCollarboneLift * std::max(0.0f, direction.y);
    b.setLocal(kCollarbones[side], turn(side == kLeft ? lift : -lift, kZ));
    const Limb& limb = kArms[side];
    const float l1 = glm::length(b.restBone(limb.root, limb.middle));
    const float l2 = glm::length(b.restBone(limb.middle, limb.end));
    const glm::vec3 shoulder = b.position(limb.root);
    const glm::vec3 target = shoulder + chest * (mirror * direction) * (arm.reach * (l1 + l2));
    const TwoBone solved = solveTwoBone(shoulder, target, l1, l2, chest * (mirror * arm.elbow));
    // The rest arm is bent a little (the forearm forward), which gives its plane.
    const glm::vec3 rest_normal =
        glm::normalize(glm::cross(b.restBone(limb.root, limb.middle), b.restBone(limb.middle, limb.end)));
    setLimb(b, limb, solved, rest_normal);
    // Straight wrists and fingers: the hand carries on the forearm's rotation.
    const glm::quat forearm = b.rotation(limb.middle);
    const Joint hand[3] = {limb.end, side == kLeft ? Joint::LEFT_FINGER_BASE : Joint::RIGHT_FINGER_BASE,
                           side == kLeft ? Joint::LEFT_HAND_FINGER1 : Joint::RIGHT_HAND_FINGER1};
    for (Joint j : hand) b.setWorld(j, forearm);
  }

  // Legs: the ankles where the key puts them, the knees forward over the toes; the feet flat,
  // pointing half way to where the pelvis faces.
  const glm::quat heading = turn(key.pelvis_yaw, kY);
  const glm::quat feet_heading = turn(0.5f * key.pelvis_yaw, kY);
  for (int side : {kLeft, kRight}) {
    const Limb& limb = kLegs[side];
    const float outward = side == kLeft ? 1.0f : -1.0f;
    b.setWorld(limb.root, glm::quat(1, 0, 0, 0));  // places the hip joint
    const glm::vec3 hip = b.position(limb.root);
    const glm::vec3 ankle =
        rest[index(limb.end)] + glm::vec3(-outward * kStanceNarrowing, 0.0f, 0.0f) + key.feet[side];
    const float l1 = glm::length(b.restBone(limb.root, limb.middle));
    const float l2 = glm::length(b.restBone(limb.middle, limb.end));
    const TwoBone solved =
        solveTwoBone(hip, ankle, l1, l2, heading * glm::vec3(outward * kKneeOutward, 0.0f, 1.0f));
    setLimb(b, limb, solved, kX);  // the knee's hinge: the body's x axis at rest
    b.setWorld(limb.end, feet_heading);
    b.setWorld(side == kLeft ? Joint::LEFT_TOE_BASE : Joint::RIGHT_TOE_BASE, feet_heading);
  }
  return b.pose();
}

// ---- the moves

// Standing at ease.
KeyPose stand() { return KeyPose(); }

ArmKey arm(glm::vec3 direction, float reach, glm::vec3 elbow) {
  ArmKey a;
  a.direction = direction;
  a.reach = reach;
  a.elbow = elbow;
  return a;
}

KeyPose withArms(KeyPose p, const ArmKey& left, const ArmKey& right) {
  p.arms[kLeft] = left;
  p.arms[kRight] = right;
  return p;
}

std::vector<KeyFrame> transfigure() {
  // Arms out to the sides, palms down, held; then folded onto the chest, the hands flat on it;
  // held there, and down again.
  const ArmKey out = arm({1.0f, 0.05f, 0.06f}, 0.99f, {0.0f, -0.4f, -1.0f});
  const ArmKey rising = arm({0.85f, -0.5f, 0.15f}, 0.97f, {0.2f, -0.2f, -1.0f});
  const ArmKey folding = arm({0.3f, -0.1f, 0.95f}, 0.6f, {1.0f, -0.6f, -0.2f});
  const ArmKey on_chest = arm({-0.66f, -0.33f, 0.68f}, 0.36f, {1.0f, -0.55f, 0.0f});
  KeyPose braced = withArms(stand(), on_chest, on_chest);
  braced.spine_pitch = 4.0f;
  braced.head_pitch = 6.0f;
  braced.hips.y = -30.0f;
  return {{0.0, stand()},
          {0.5, stand()},
          {0.78, withArms(stand(), rising, rising)},
          {1.0, withArms(stand(), out, out)},
          {1.4, withArms(stand(), out, out)},
          {1.68, withArms(stand(), folding, folding)},
          {1.9, braced},
          {2.55, braced},
          {3.0, stand()},
          {3.3, stand()}};
}

std::vector<KeyFrame> crouch() {
  // Down into a deep crouch, hips back, trunk over the knees, forearms up in a guard before the
  // face; held, and up again.
  KeyPose down;
  down.hips = {0.0f, -470.0f, -90.0f};
  down.pelvis_pitch = 28.0f;
  down.spine_pitch = 12.0f;
  down.head_pitch = -28.0f;
  // In the chest's frame, which leans forward with the trunk: up-forward here is forward there.
  const ArmKey guard = arm({-0.05f, 0.55f, 0.83f}, 0.5f, {0.35f, -1.0f, 0.1f});
  down.arms[kLeft] = down.arms[kRight] = guard;
  KeyPose going = down;
  going.hips = {0.0f, -300.0f, -50.0f};
  going.pelvis_pitch = 18.0f;
  going.spine_pitch = 9.0f;
  going.head_pitch = -15.0f;
  going.arms[kLeft] = going.arms[kRight] = arm({0.05f, -0.1f, 0.99f}, 0.65f, {0.3f, -1.0f, -0.2f});
  KeyPose held = down;
  held.hips.y = -480.0f;
  return {{0.0, stand()}, {0.45, stand()}, {0.75, going},   {0.98, down},
          {1.75, held},   {2.05, going},   {2.35, stand()}, {2.8, stand()}};
}

std::vector<KeyFrame> sidestepLeft() {
  // Weight onto the right foot, the left foot out to the left, weight across, the right foot
  // follows; the arms swing out a little for balance.
  constexpr float kStep = 360.0f;  // mm
  const ArmKey balance = arm({0.45f, -0.88f, 0.1f}, 0.95f, {0.2f, 0.0f, -1.0f});
  KeyPose shift = stand();
  shift.hips = {-25.0f, -25.0f, 0.0f};
  shift.pelvis_roll = -2.0f;
  KeyPose reach = shift;
  reach.feet[kLeft] = {0.45f * kStep, 70.0f, 10.0f};
  reach.hips = {0.25f * kStep, -40.0f, 0.0f};
  reach.pelvis_roll = 3.0f;
  reach.spine_roll = -3.0f;
  reach.arms[kLeft] = balance;
  KeyPose landed = reach;
  landed.feet[kLeft] = {kStep, 0.0f, 0.0f};
  landed.hips = {0.5f * kStep, -45.0f, 0.0f};
  landed.pelvis_roll = 2.0f;
  KeyPose follow = landed;
  follow.feet[kRight] = {0.55f * kStep, 65.0f, 5.0f};
  follow.hips = {0.85f * kStep, -30.0f, 0.0f};
  follow.pelvis_roll = -2.5f;
  follow.arms[kLeft] = stand().arms[kLeft];
  follow.arms[kRight] = balance;
  KeyPose done = stand();
  done.feet[kLeft] = done.feet[kRight] = {kStep, 0.0f, 0.0f};
  done.hips = {kStep, -15.0f, 0.0f};
  return {{0.0, stand()}, {0.45, stand()}, {0.62, shift}, {0.82, reach},
          {0.98, landed}, {1.18, follow},  {1.4, done},   {2.6, done}};
}

std::vector<KeyFrame> sidestepRight() {
  std::vector<KeyFrame> keys = sidestepLeft();
  for (KeyFrame& k : keys) k.pose = mirrored(k.pose);
  return keys;
}

std::vector<KeyFrame> swingRightArm() {
  // The right arm drawn back and down, the trunk turning right to load the swing; then swung
  // up and forward over the head as the trunk turns back; held a moment, and lowered.
  const ArmKey back = arm({0.25f, -0.82f, -0.52f}, 0.95f, {0.3f, 0.2f, -1.0f});
  const ArmKey through = arm({0.15f, -0.1f, 0.99f}, 0.97f, {0.4f, -1.0f, 0.0f});
  const ArmKey up = arm({0.12f, 0.93f, 0.35f}, 0.98f, {0.6f, 0.0f, -0.5f});
  const ArmKey left_low = arm({0.3f, -0.93f, 0.15f}, 0.9f, {0.2f, 0.0f, -1.0f});
  KeyPose wind = stand();
  wind.arms[kRight] = back;
  wind.arms[kLeft] = left_low;
  wind.spine_yaw = -12.0f;
  wind.pelvis_yaw = -5.0f;
  wind.hips.y = -45.0f;
  wind.spine_pitch = 5.0f;
  KeyPose mid = wind;
  mid.arms[kRight] = through;
  mid.spine_yaw = 2.0f;
  mid.pelvis_yaw = 0.0f;
  mid.hips.y = -30.0f;
  KeyPose top = mid;
  top.arms[kRight] = up;
  top.spine_yaw = 10.0f;
  top.pelvis_yaw = 4.0f;
  top.spine_pitch = -3.0f;
  top.head_pitch = -8.0f;
  top.hips.y = -5.0f;
  return {{0.0, stand()}, {0.45, stand()}, {0.85, wind},    {1.02, mid},
          {1.18, top},    {1.55, top},     {2.05, stand()}, {2.6, stand()}};
}

std::vector<KeyFrame> raiseLowerArms() {
  // Both arms swept up by the sides into a V above the head, and straight back down.
  const ArmKey side = arm({0.95f, -0.05f, 0.25f}, 0.98f, {0.0f, -0.5f, -1.0f});
  const ArmKey up = arm({0.36f, 0.93f, 0.08f}, 0.98f, {0.8f, 0.0f, -0.6f});
  KeyPose raised = withArms(stand(), up, up);
  raised.head_pitch = -6.0f;
  raised.spine_pitch = -2.0f;
  return {{0.0, stand()}, {0.45, stand()}, {0.64, withArms(stand(), side, side)},
          {0.82, raised}, {0.95, raised},  {1.1, withArms(stand(), side, side)},
          {1.3, stand()}, {2.4, stand()}};
}

}  // namespace

KeyPose mirrored(const KeyPose& p) {
  KeyPose m = p;
  m.hips.x = -p.hips.x;
  m.pelvis_yaw = -p.pelvis_yaw;
  m.pelvis_roll = -p.pelvis_roll;
  m.spine_yaw = -p.spine_yaw;
  m.spine_roll = -p.spine_roll;
  // Arms are keyed in their own side's terms: mirroring swaps them.
  m.arms[kLeft] = p.arms[kRight];
  m.arms[kRight] = p.arms[kLeft];
  for (int side : {kLeft, kRight}) {
    m.feet[side] = p.feet[1 - side];
    m.feet[side].x = -p.feet[1 - side].x;
  }
  return m;
}

std::vector<Pose> animate(const RestSkeleton& skeleton, const std::vector<KeyFrame>& keys, double fps) {
  if (keys.size() < 2) throw std::invalid_argument("animate: fewer than two key frames");
  if (!(fps > 0.0) || !std::isfinite(fps)) throw std::invalid_argument("animate: fps must be positive");
  for (size_t k = 1; k < keys.size(); ++k)
    if (!(keys[k].time > keys[k - 1].time)) throw std::invalid_argument("animate: key times must increase");

  std::vector<double> times;
  for (const KeyFrame& k : keys) times.push_back(k.time);
  std::vector<MonotoneCurve> curves;
  for (int c = 0; c < kChannels; ++c) {
    std::vector<float> values;
    for (const KeyFrame& k : keys) values.push_back(toChannels(k.pose)[c]);
    curves.emplace_back(times, std::move(values));
  }

  const double t0 = keys.front().time, t1 = keys.back().time;
  const int frames = static_cast<int>(std::floor((t1 - t0) * fps + 1e-9)) + 1;
  std::vector<Pose> poses;
  poses.reserve(frames);
  for (int f = 0; f < frames; ++f) {
    const double t = t0 + f / fps;
    std::array<float, kChannels> c;
    for (int k = 0; k < kChannels; ++k) c[k] = curves[k](t);
    KeyPose p = fromChannels(c);
    p.hips.x += sway(kSwayHipsX, t);
    p.pelvis_roll += sway(kSwayPelvisRoll, t);
    p.pelvis_yaw += sway(kSwayPelvisYaw, t);
    p.spine_yaw += sway(kSwaySpineYaw, t);
    p.spine_pitch += sway(kSwayBreath, t);
    p.head_pitch += sway(kSwayHead, t);
    poses.push_back(buildPose(skeleton, p));
  }
  return poses;
}

std::vector<KeyFrame> moveKeys(Move move) {
  switch (move) {
    case Move::kTransfigure:
      return transfigure();
    case Move::kCrouch:
      return crouch();
    case Move::kSidestepLeft:
      return sidestepLeft();
    case Move::kSidestepRight:
      return sidestepRight();
    case Move::kSwingRightArm:
      return swingRightArm();
    case Move::kRaiseLowerArms:
      return raiseLowerArms();
  }
  throw std::invalid_argument("moveKeys: unknown move");
}

std::vector<Move> allMovesSequence() {
  return {Move::kTransfigure,   Move::kCrouch,        Move::kSidestepLeft,
          Move::kSidestepRight, Move::kSwingRightArm, Move::kRaiseLowerArms};
}

std::vector<ScheduledMove> allMovesSchedule(double pause) {
  if (!(pause > 0.0) || !std::isfinite(pause))
    throw std::invalid_argument("allMovesSchedule: the pause must be positive");
  std::vector<ScheduledMove> schedule;
  double start = 0.0;
  for (Move move : allMovesSequence()) {
    const std::vector<KeyFrame> keys = moveKeys(move);
    const double end = start + keys.back().time - keys.front().time;
    schedule.push_back({move, start, end});
    start = end + pause;
  }
  return schedule;
}

std::vector<KeyFrame> allMovesKeys(double pause) {
  std::vector<KeyFrame> all;
  // Where the last clip left the person: its last key's hips and feet (the sidesteps move them).
  float hips_shift = 0.0f;
  float feet_shift[2] = {0.0f, 0.0f};
  for (const ScheduledMove& scheduled : allMovesSchedule(pause)) {
    const std::vector<KeyFrame> keys = moveKeys(scheduled.move);
    for (const KeyFrame& k : keys) {
      KeyFrame shifted = k;
      shifted.time += scheduled.start - keys.front().time;
      shifted.pose.hips.x += hips_shift;
      for (int side : {kLeft, kRight}) shifted.pose.feet[side].x += feet_shift[side];
      all.push_back(shifted);
    }
    hips_shift = all.back().pose.hips.x;
    for (int side : {kLeft, kRight}) feet_shift[side] = all.back().pose.feet[side].x;
  }
  KeyFrame end = all.back();
  end.time += pause;
  all.push_back(end);
  return all;
}

std::string moveClipBvh(const RestSkeleton& skeleton, const std::vector<Pose>& poses, double fps) {
  BvhWriteOptions options;
  options.frame_time = 1.0 / fps;
  options.unit = LengthUnit::kMillimetre;
  return formatBvh(skeleton, poses, options);
}

}  // namespace mocap
