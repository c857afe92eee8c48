// A body-like figure of tubes, a sphere and boxes with known dimensions, for the renderer's tests
// and benchmark (the real body mesh, MakeHuman's proxy741, comes from libcore/body). Default
// resolution: about 1,550 triangles, like the proxy. Header-only; not part of the library.
#pragma once

#include <cmath>
#include <cstdint>

#include <glm/glm.hpp>

#include "render/renderer.h"

namespace mocap {
namespace synthetic {

/// A closed tube from `a` to `b` with an elliptic cross-section (`radius_major` along the part
/// of `major_hint` perpendicular to the axis), `rings` bands along its length, capped by fans.
inline void addTube(RenderMesh& mesh, const glm::vec3& a, const glm::vec3& b, float radius_major,
                    float radius_minor, const glm::vec3& major_hint, BodyPart part,
                    int segments = 16, int rings = 1) {
  const glm::vec3 axis = glm::normalize(b - a);
  glm::vec3 u = major_hint - glm::dot(major_hint, axis) * axis;
  if (glm::length(u) < 1e-4f) {
    // The hint runs along the axis: any perpendicular will do.
    u = std::fabs(axis.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 0, 1);
    u -= glm::dot(u, axis) * axis;
  }
  u = glm::normalize(u);
  const glm::vec3 w = glm::cross(axis, u);
  const auto first = static_cast<std::uint32_t>(mesh.vertices.size());
  for (int r = 0; r <= rings; ++r) {
    const glm::vec3 centre = a + (b - a) * (static_cast<float>(r) / rings);
    for (int s = 0; s < segments; ++s) {
      const float angle = 2.0f * 3.14159265f * s / segments;
      mesh.vertices.push_back(centre + radius_major * std::cos(angle) * u +
                              radius_minor * std::sin(angle) * w);
    }
  }
  const auto cap_a = static_cast<std::uint32_t>(mesh.vertices.size());
  mesh.vertices.push_back(a);
  mesh.vertices.push_back(b);
  const auto add = [&](std::uint32_t i, std::uint32_t j, std::uint32_t k) {
    mesh.triangles.push_back({i, j, k});
    mesh.triangle_parts.push_back(part);
  };
  const auto at = [&](int ring, int s) {
    return first + static_cast<std::uint32_t>(ring * segments + (s % segments));
  };
  for (int r = 0; r < rings; ++r)
    for (int s = 0; s < segments; ++s) {
      add(at(r, s), at(r, s + 1), at(r + 1, s + 1));
      add(at(r, s), at(r + 1, s + 1), at(r + 1, s));
    }
  for (int s = 0; s < segments; ++s) {
    add(cap_a, at(0, s + 1), at(0, s));
    add(cap_a + 1, at(rings, s), at(rings, s + 1));
  }
}

/// A UV sphere of `bands` latitude bands and `segments` longitudes.
inline void addSphere(RenderMesh& mesh, const glm::vec3& centre, float radius, BodyPart part,
                      int segments = 20, int bands = 12) {
  const auto first = static_cast<std::uint32_t>(mesh.vertices.size());
  mesh.vertices.push_back(centre + glm::vec3(0, radius, 0));
  for (int b = 1; b < bands; ++b) {
    const float polar = 3.14159265f * b / bands;
    for (int s = 0; s < segments; ++s) {
      const float azimuth = 2.0f * 3.14159265f * s / segments;
      mesh.vertices.push_back(centre + radius * glm::vec3(std::sin(polar) * std::cos(azimuth),
                                                          std::cos(polar),
                                                          std::sin(polar) * std::sin(azimuth)));
    }
  }
  const auto bottom = static_cast<std::uint32_t>(mesh.vertices.size());
  mesh.vertices.push_back(centre - glm::vec3(0, radius, 0));
  const auto at = [&](int band, int s) {  // band in 1 .. bands-1
    return first + 1 + static_cast<std::uint32_t>((band - 1) * segments + (s % segments));
  };
  const auto add = [&](std::uint32_t i, std::uint32_t j, std::uint32_t k) {
    mesh.triangles.push_back({i, j, k});
    mesh.triangle_parts.push_back(part);
  };
  for (int s = 0; s < segments; ++s) {
    add(first, at(1, s + 1), at(1, s));
    add(bottom, at(bands - 1, s), at(bands - 1, s + 1));
  }
  for (int b = 1; b + 1 < bands; ++b)
    for (int s = 0; s < segments; ++s) {
      add(at(b, s), at(b, s + 1), at(b + 1, s + 1));
      add(at(b, s), at(b + 1, s + 1), at(b + 1, s));
    }
}

/// An axis-aligned box.
inline void addBox(RenderMesh& mesh, const glm::vec3& lo, const glm::vec3& hi, BodyPart part) {
  const auto first = static_cast<std::uint32_t>(mesh.vertices.size());
  for (int i = 0; i < 8; ++i)
    mesh.vertices.emplace_back(i & 1 ? hi.x : lo.x, i & 2 ? hi.y : lo.y, i & 4 ? hi.z : lo.z);
  static const int kFaces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                   {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& f : kFaces) {
    mesh.triangles.push_back({first + f[0], first + f[1], first + f[2]});
    mesh.triangles.push_back({first + f[0], first + f[2], first + f[3]});
    mesh.triangle_parts.push_back(part);
    mesh.triangle_parts.push_back(part);
  }
}

/// Arm directions from the shoulder (unit vectors, body frame): down, out to the side, up.
inline const glm::vec3 kDown(0, -1, 0), kUp(0, 1, 0), kLeftOut(1, 0, 0), kRightOut(-1, 0, 0);

/// The figure's pose and proportions. Dimensions for height = 1700 mm scale with `height`.
struct FigureOptions {
  glm::vec3 position{0.0f};    ///< where the figure stands (between the feet, on the ground)
  float height = 1700.0f;      ///< top of the head above the soles
  float foot_forward = 170.0f; ///< how far the toes reach ahead (+z) of the ankles
  glm::vec3 left_upper_arm = kDown, left_fore_arm = kDown;    ///< directions, body frame
  glm::vec3 right_upper_arm = kDown, right_fore_arm = kDown;
  bool left_arm = true, right_arm = true;  ///< leave an arm out (to add one by hand)
};

/// Where the shoulders are (mm, figure at the origin, height 1700 mm before scaling).
inline glm::vec3 leftShoulder(const FigureOptions& o) {
  return o.position + (o.height / 1700.0f) * glm::vec3(200, 1400, 0);
}
inline glm::vec3 rightShoulder(const FigureOptions& o) {
  return o.position + (o.height / 1700.0f) * glm::vec3(-200, 1400, 0);
}
inline constexpr float kUpperArmLength = 300.0f, kForeArmLength = 260.0f, kHandLength = 180.0f;

/// One arm: upper arm, forearm and hand, from the shoulder along the two directions.
inline void addArm(RenderMesh& mesh, const glm::vec3& shoulder, const glm::vec3& upper_direction,
                   const glm::vec3& fore_direction, bool left, float scale) {
  const glm::vec3 elbow = shoulder + scale * kUpperArmLength * glm::normalize(upper_direction);
  const glm::vec3 wrist = elbow + scale * kForeArmLength * glm::normalize(fore_direction);
  const glm::vec3 tip = wrist + scale * kHandLength * glm::normalize(fore_direction);
  const glm::vec3 flat(0, 0, 1);  // the palm faces the camera for arms in the frontal plane
  addTube(mesh, shoulder, elbow, scale * 48, scale * 48, flat,
          left ? BodyPart::LEFT_UPPER_ARM : BodyPart::RIGHT_UPPER_ARM);
  addTube(mesh, elbow, wrist, scale * 40, scale * 40, flat,
          left ? BodyPart::LEFT_LOWER_ARM : BodyPart::RIGHT_LOWER_ARM);
  addTube(mesh, wrist, tip, scale * 18, scale * 42, flat,
          left ? BodyPart::LEFT_HAND : BodyPart::RIGHT_HAND, 8);
}

/// The standing figure: head, neck, torso, two arms, two legs, two feet.
inline RenderMesh figure(const FigureOptions& o = FigureOptions()) {
  RenderMesh mesh;
  const float k = o.height / 1700.0f;
  const auto at = [&](float x, float y, float z) { return o.position + k * glm::vec3(x, y, z); };
  const glm::vec3 across(1, 0, 0);
  addSphere(mesh, at(0, 1585, 0), k * 115, BodyPart::HEAD);
  addTube(mesh, at(0, 1400, 0), at(0, 1480, 0), k * 55, k * 55, across, BodyPart::HEAD);
  addTube(mesh, at(0, 860, 0), at(0, 1450, 0), k * 170, k * 110, across, BodyPart::TORSO, 32, 6);
  if (o.left_arm) addArm(mesh, leftShoulder(o), o.left_upper_arm, o.left_fore_arm, true, k);
  if (o.right_arm) addArm(mesh, rightShoulder(o), o.right_upper_arm, o.right_fore_arm, false, k);
  for (const float side : {1.0f, -1.0f}) {
    const bool left = side > 0;
    addTube(mesh, at(side * 95, 880, 0), at(side * 95, 480, 0), k * 75, k * 75, across,
            left ? BodyPart::LEFT_THIGH : BodyPart::RIGHT_THIGH);
    addTube(mesh, at(side * 95, 480, 0), at(side * 95, 70, 0), k * 52, k * 52, across,
            left ? BodyPart::LEFT_SHIN : BodyPart::RIGHT_SHIN);
    addBox(mesh, at(side * 95 - 50, 0, -50), at(side * 95 + 50, 70, 0) + glm::vec3(0, 0, o.foot_forward),
           left ? BodyPart::LEFT_FOOT : BodyPart::RIGHT_FOOT);
  }
  return mesh;
}

}  // namespace synthetic
}  // namespace mocap
