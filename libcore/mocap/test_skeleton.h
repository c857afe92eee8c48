// A rest skeleton for the mocap tests and benchmark (not part of libcore), until they can take
// the body model's.
#pragma once

#include "body/pose.h"

namespace mocap::test {

/// An A-pose after MakeHuman's cmu_mb rig on its default base mesh (joint heads from the rig's
/// vertex references, decimetres × 100, lifted so the soles are at y = 0): the body model's own
/// skeleton is built elsewhere, this is a stand-in with the same layout. Arms 45° down with the
/// forearms forward, feet forward; facing +z, left +x.
inline RestSkeleton aPoseSkeleton() {
  RestSkeleton s;
  const auto set = [&](Joint j, float x, float y, float z) { s.joints[index(j)] = glm::vec3(x, y, z); };
  set(Joint::HIPS, 0, 917.7f, 14.4f);
  set(Joint::LOWER_BACK, 0, 963.7f, -9.6f);
  set(Joint::SPINE, 0, 1124.7f, 25.9f);
  set(Joint::SPINE1, 0, 1277.9f, -7.1f);
  set(Joint::NECK, 0, 1434.0f, 6.8f);
  set(Joint::NECK1, 0, 1488.3f, 11.4f);
  set(Joint::HEAD, 0, 1542.5f, 16.1f);
  for (const float side : {1.0f, -1.0f}) {
    const bool left = side > 0;
    set(left ? Joint::LEFT_SHOULDER : Joint::RIGHT_SHOULDER, side * 26.6f, 1364.1f, 69.4f);
    set(left ? Joint::LEFT_ARM : Joint::RIGHT_ARM, side * 167.7f, 1369.6f, 14.6f);
    set(left ? Joint::LEFT_FORE_ARM : Joint::RIGHT_FORE_ARM, side * 312.9f, 1194.3f, 13.2f);
    set(left ? Joint::LEFT_HAND : Joint::RIGHT_HAND, side * 431.2f, 1090.2f, 175.7f);
    set(left ? Joint::LEFT_FINGER_BASE : Joint::RIGHT_FINGER_BASE, side * 429.1f, 1067.6f, 196.9f);
    set(left ? Joint::LEFT_HAND_FINGER1 : Joint::RIGHT_HAND_FINGER1, side * 449.6f, 1048.0f, 264.4f);
    set(left ? Joint::LEFT_UP_LEG : Joint::RIGHT_UP_LEG, side * 110.4f, 893.6f, 12.3f);
    set(left ? Joint::LEFT_LEG : Joint::RIGHT_LEG, side * 158.1f, 475.5f, 32.0f);
    set(left ? Joint::LEFT_FOOT : Joint::RIGHT_FOOT, side * 219.6f, 100.2f, -0.9f);
    set(left ? Joint::LEFT_TOE_BASE : Joint::RIGHT_TOE_BASE, side * 230.9f, 44.7f, 135.3f);
  }
  return s;
}

}  // namespace mocap::test
