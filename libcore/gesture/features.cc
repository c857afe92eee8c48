#include "features.h"

#include <algorithm>
#include <cmath>

namespace mocap {

namespace {

// The chest point: this far from Spine1 towards Neck, and this many trunk lengths in front of
// the spine — about the sternum of the bodies of models/body, where hands laid on the chest rest.
constexpr float kChestAlongSpine = 0.4f;
constexpr float kChestInFront = 0.25f;

const glm::vec3& at(const std::array<glm::vec3, kNumJoints>& joints, Joint j) { return joints[index(j)]; }

float chainLength(const std::array<glm::vec3, kNumJoints>& joints, std::initializer_list<Joint> chain) {
  float length = 0.0f;
  const Joint* previous = nullptr;
  for (const Joint& j : chain) {
    if (previous) length += glm::length(at(joints, j) - at(joints, *previous));
    previous = &j;
  }
  return length;
}

// `v` without its component along the unit vector `up`, normalised; `fallback` when that is
// too short to have a direction.
glm::vec3 horizontalDirection(const glm::vec3& v, const glm::vec3& up, const glm::vec3& fallback) {
  const glm::vec3 h = v - glm::dot(v, up) * up;
  const float n = glm::length(h);
  return n > 1e-3f * std::max(1.0f, glm::length(v)) ? h / n : fallback;
}

}  // namespace

bool BodyDimensions::valid() const {
  return arm[0] > 0.0f && arm[1] > 0.0f && leg > 0.0f && trunk > 0.0f && std::isfinite(arm[0]) &&
         std::isfinite(arm[1]) && std::isfinite(leg) && std::isfinite(trunk);
}

BodyDimensions measureBody(const std::array<glm::vec3, kNumJoints>& joints) {
  BodyDimensions d;
  d.arm[0] = chainLength(joints, {Joint::LEFT_ARM, Joint::LEFT_FORE_ARM, Joint::LEFT_HAND});
  d.arm[1] = chainLength(joints, {Joint::RIGHT_ARM, Joint::RIGHT_FORE_ARM, Joint::RIGHT_HAND});
  d.leg = 0.5f * (chainLength(joints, {Joint::LEFT_UP_LEG, Joint::LEFT_LEG, Joint::LEFT_FOOT}) +
                  chainLength(joints, {Joint::RIGHT_UP_LEG, Joint::RIGHT_LEG, Joint::RIGHT_FOOT}));
  d.trunk = chainLength(joints, {Joint::HIPS, Joint::LOWER_BACK, Joint::SPINE, Joint::SPINE1, Joint::NECK});
  d.frames = 1;
  return d;
}

void accumulateBody(BodyDimensions& dims, const BodyDimensions& pose, int max_frames) {
  if (!pose.valid()) return;
  const int n = std::min(dims.frames + 1, std::max(1, max_frames));
  const float w = 1.0f / static_cast<float>(n);
  auto blend = [w](float& mean, float value) { mean += w * (value - mean); };
  if (dims.frames == 0) dims = BodyDimensions{};
  blend(dims.arm[0], pose.arm[0]);
  blend(dims.arm[1], pose.arm[1]);
  blend(dims.leg, pose.leg);
  blend(dims.trunk, pose.trunk);
  dims.frames = std::min(dims.frames + 1, std::max(1, max_frames));
}

PoseFeatures poseFeatures(const std::array<glm::vec3, kNumJoints>& joints, const BodyDimensions& dims,
                          const glm::vec3& up) {
  PoseFeatures f;
  // A fixed horizontal basis: the camera's x made horizontal, and up × it.
  const glm::vec3 ground_x = horizontalDirection(glm::vec3(1, 0, 0), up, glm::vec3(0, 0, 1));
  const glm::vec3 ground_y = glm::cross(up, ground_x);
  auto toGround = [&](const glm::vec3& v) { return glm::vec2(glm::dot(v, ground_x), glm::dot(v, ground_y)); };

  // The person's left: from the hip line for the heading (the pelvis carries the steps), from
  // the shoulder line for the arms (the chest carries them, and twists against the pelvis).
  const glm::vec3 hip_left =
      horizontalDirection(at(joints, Joint::LEFT_UP_LEG) - at(joints, Joint::RIGHT_UP_LEG), up, ground_x);
  const glm::vec3 chest_left =
      horizontalDirection(at(joints, Joint::LEFT_ARM) - at(joints, Joint::RIGHT_ARM), up, hip_left);
  // left × up = forward, as in the body frame of body/pose.h (left +x, up +y, forward +z).
  const glm::vec3 chest_forward = glm::cross(chest_left, up);

  const glm::vec3& spine1 = at(joints, Joint::SPINE1);
  f.chest = spine1 + kChestAlongSpine * (at(joints, Joint::NECK) - spine1) +
            kChestInFront * dims.trunk * chest_forward;

  constexpr Joint kShoulders[2] = {Joint::LEFT_ARM, Joint::RIGHT_ARM};
  constexpr Joint kWrists[2] = {Joint::LEFT_HAND, Joint::RIGHT_HAND};
  for (int side = 0; side < 2; ++side) {
    const glm::vec3 v = at(joints, kWrists[side]) - at(joints, kShoulders[side]);
    const glm::vec3 outward = side == 0 ? chest_left : -chest_left;
    ArmFeatures& a = f.arms[side];
    a.height = glm::dot(v, up) / dims.arm[side];
    a.lateral = glm::dot(v, outward) / dims.arm[side];
    a.forward = glm::dot(v, chest_forward) / dims.arm[side];
    a.chest = glm::length(at(joints, kWrists[side]) - f.chest) / dims.trunk;
  }

  const glm::vec3& hips = at(joints, Joint::HIPS);
  const glm::vec3& left_ankle = at(joints, Joint::LEFT_FOOT);
  const glm::vec3& right_ankle = at(joints, Joint::RIGHT_FOOT);
  const float lower_ankle = std::min(glm::dot(left_ankle, up), glm::dot(right_ankle, up));
  f.hip_height = (glm::dot(hips, up) - lower_ankle) / dims.leg;
  f.hips_level = glm::dot(hips, up) / dims.leg;
  f.hips_ground = toGround(hips) / dims.leg;
  f.left_ground = toGround(hip_left);
  f.ankles_ground = {toGround(left_ankle) / dims.leg, toGround(right_ankle) / dims.leg};
  f.feet_height_difference = std::abs(glm::dot(left_ankle - right_ankle, up)) / dims.leg;
  return f;
}

}  // namespace mocap
