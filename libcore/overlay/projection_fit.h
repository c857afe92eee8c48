// The pinhole projection a pose was made with, recovered from the pose itself.
//
// A pose meta carries its joints twice: in 3D (mm, camera frame) and in 2D (pixels of the buffer
// it rides on), but not the focal length or principal point that relate them. Those are fitted
// here from the pairs, per image axis:  u = fx·x/z + cx,  v = fy·y/z + cy.  Both are linear in
// the unknowns, so each axis is a least-squares line through (x/z, u) or (y/z, v). A rescale of
// the buffer upstream (videoscale maps pixel centres, u' = (u + ½)·s − ½) is affine in u as well,
// so the fit follows it exactly, anisotropic scales included.
#pragma once

#include <optional>
#include <vector>

#include <glm/glm.hpp>

#include "render/camera.h"

namespace mocap {

/// @brief A fitted projection and how well it explains the points.
struct ProjectionFit {
  PinholeIntrinsics intrinsics;  ///< width and height as given to fitProjection
  int points = 0;                ///< pairs used (those in front of the camera)
  double rms_px = 0.0;           ///< root-mean-square reprojection error
  double max_px = 0.0;           ///< largest reprojection error
  /// An axis whose points were too close to a line through the optical centre to fit its own
  /// focal length borrowed the other axis's (square pixels assumed).
  bool square_pixels_assumed = false;
};

/// @brief Options of fitProjection.
struct ProjectionFitOptions {
  /// Points closer to the camera plane than this (mm) are not used: their x/z is unstable.
  double min_depth_mm = 10.0;
  /// An axis is fitted on its own only when the spread (standard deviation) of its normalised
  /// coordinate x/z (or y/z) is at least this; 2e-3 is about 7 mm across at 3.5 m.
  double min_spread = 2e-3;

  bool Check() const;
};

/// @brief Fits fx, cx, fy, cy such that pixels[i] ≈ project(camera_points[i]), for an image of
/// `width`×`height` (copied into the result). Returns nothing when fewer than three points are
/// in front of the camera, when both axes are degenerate, or when a focal length comes out
/// non-positive or not finite (the pairs are then no pinhole projection).
std::optional<ProjectionFit> fitProjection(const std::vector<glm::vec3>& camera_points,
                                           const std::vector<glm::vec2>& pixels, int width,
                                           int height,
                                           const ProjectionFitOptions& options = {});

}  // namespace mocap
