// The pinhole camera that watches the person: intrinsics, and where it stands in the world frame
// of body/pose.h (right-handed, mm, y up, ground at y = 0, the person at the origin facing +z).
//
// Conventions
// - Camera frame as OpenCV's: x right, y down, z forward (along the optical axis).
// - Pixel coordinates as OpenCV's: (u, v) = (column, row) with (0, 0) the *centre* of the
//   top-left pixel, so pixel (i, j) covers [i − ½, i + ½] × [j − ½, j + ½]. A centred principal
//   point is therefore ((W − 1)/2, (H − 1)/2).
// - The camera stands on the +z side of the origin, `distance` mm away horizontally,
//   `height` mm above the ground and `lateral` mm along +x, looking towards −z (the camera looks
//   straight along −z, it does not pan towards the person), pitched down by `tilt` degrees.
//   With the person facing +z, their left side (+x) appears on the right of the image.
//
// Default camera (DESIGN.md §4 "Camera defaults", the paper's setup of §1.6: one fixed camera
// at 320×240 watching the whole body)
// - f = 300 px at 320×240: 56.1° horizontal, 43.6° vertical field of view, the principal point
//   at the image centre.
// - height 1200 mm, distance 3500 mm. A 1700 mm adult at the origin is then f·H/Z = 145.7 px
//   tall and ±1.87 m of floor width is in view at their depth — room for arms out to the sides
//   (≈1.7 m span) and a step sideways.
// - tilt 2° down. It balances the two extremes the game needs (§1.8): fingertips of both arms
//   raised straight up (≈ 1.3·H ≈ 2200 mm, 15.9° above the camera's horizon at 3.5 m) and the
//   toes (y = 0, ~200 mm in front of the body: 20.0° below the horizon). Their mid-angle is
//   2.0° below the horizon, so tilting by that leaves each ≈ 3.8° (≈ 22 px) from the top and
//   bottom edges; a level camera would put the toes 11 px from the bottom. Tilt shortens the
//   standing figure only slightly: 144.9 px instead of 145.7. A crouch only moves the head down,
//   so it always fits.
// Other resolutions scale the intrinsics (640×480 doubles f): see Camera::scaled().
#pragma once

#include <glm/glm.hpp>

namespace mocap {

/// @brief Pinhole intrinsics: focal lengths and principal point in pixels, and the image size.
struct PinholeIntrinsics {
  static constexpr int kDefaultWidth = 320;
  static constexpr int kDefaultHeight = 240;
  static constexpr float kDefaultFocal = 300.0f;  ///< px at 320×240 (DESIGN.md §4)
  /// The largest image side accepted (the renderer's framebuffer limit).
  static constexpr int kMaxSide = 16384;

  int width = kDefaultWidth;
  int height = kDefaultHeight;
  float fx = kDefaultFocal;
  float fy = kDefaultFocal;
  float cx = (kDefaultWidth - 1) * 0.5f;   ///< px, pixel-centre convention (see the header)
  float cy = (kDefaultHeight - 1) * 0.5f;

  /// @brief Sizes in (0, kMaxSide], focal lengths positive, everything finite.
  bool Check() const;

  /// @brief The same optics at another resolution: focal lengths scale with the size, and the
  /// principal point is mapped with the pixel-centre convention, c' = (c + ½)·s − ½.
  PinholeIntrinsics scaled(int new_width, int new_height) const;
};

/// @brief Where the camera stands relative to the world origin (see the header for the frame).
struct CameraPlacement {
  static constexpr float kDefaultHeight = 1200.0f;   ///< mm above the ground
  static constexpr float kDefaultDistance = 3500.0f; ///< mm from the origin along +z
  static constexpr float kDefaultTilt = 2.0f;        ///< degrees, downwards

  float height = kDefaultHeight;
  float distance = kDefaultDistance;
  float tilt = kDefaultTilt;
  float lateral = 0.0f;  ///< mm along +x

  /// @brief Finite values, distance > 0, |tilt| < 90°.
  bool Check() const;
};

/// @brief A pinhole camera in the world frame of body/pose.h.
struct Camera {
  PinholeIntrinsics intrinsics;
  CameraPlacement placement;

  /// @brief The default camera (see the header) at `width`×`height`, i.e. the 320×240 default
  /// scaled to that size.
  static Camera standard(int width = PinholeIntrinsics::kDefaultWidth,
                         int height = PinholeIntrinsics::kDefaultHeight);

  /// @brief Both parts valid.
  bool Check() const;

  /// @brief The rigid transform taking world points (mm) to the camera frame (mm; x right,
  /// y down, z forward): x_cam = R·x_world + t.
  glm::mat4 camFromWorld() const;

  /// @brief The camera centre in the world frame (mm).
  glm::vec3 centre() const;

  /// @brief A world point in the camera frame.
  glm::vec3 toCamera(const glm::vec3& world) const;

  /// @brief The pixel a camera-frame point projects to: (fx·x/z + cx, fy·y/z + cy). The point
  /// must be in front of the camera (z > 0); the result is meaningless otherwise.
  glm::vec2 projectCamera(const glm::vec3& cam) const;

  /// @brief The pixel a world point projects to (the point must be in front of the camera).
  glm::vec2 project(const glm::vec3& world) const;

  /// @brief The same camera, same placement, at another resolution (intrinsics scaled).
  Camera scaled(int new_width, int new_height) const;
};

}  // namespace mocap
