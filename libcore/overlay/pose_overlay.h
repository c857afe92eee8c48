// Drawing a pose over a video frame, for the poseoverlay element: the body model shaded in the
// pose (as in Figure 5 of the paper), the skeleton between the 2D joints, the observed
// silhouette against the model's, and a panel of status text. Everything is an OpenCV picture
// (BGR and an opacity) of a rectangle of the frame; blending it into a frame of whatever format
// is the element's business.
//
// Alignment. The 2D joints of a pose are the truth about where it lies in the frame; the mesh is
// rendered with the camera fitted to the pose's own 3D→2D pairs (overlay/projection_fit.h) and
// posed from its root and rotations, so the mesh's joints land on those 2D joints (within
// 0.01 px when the body model is the one the pose was made with; jointErrorPx() says how far).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>
#include <opencv2/core.hpp>

#include "body/body_model.h"
#include "body/pose.h"
#include "body/skeleton.h"
#include "render/camera.h"
#include "render/renderer.h"

namespace mocap {

/// @brief A pose as the pose meta carries it (docs/metadata.md): camera frame (mm; x right,
/// y down, z forward) and pixels of the frame it is drawn on.
struct CameraFramePose {
  glm::vec3 root{0.0f};  ///< the Hips
  /// Each joint's rotation relative to its parent and to the rest pose; the root's relative to
  /// the camera frame.
  std::array<glm::quat, kNumJoints> rotations;
  std::array<glm::vec3, kNumJoints> joints_camera{};
  std::array<glm::vec2, kNumJoints> joints_image{};  ///< pixel centres at integers
  std::uint32_t occluded_parts = 0;                  ///< bit p: BodyPart p hidden

  CameraFramePose() { rotations.fill(glm::quat(1.0f, 0.0f, 0.0f, 0.0f)); }
  /// @brief Everything finite, rotations of non-zero length.
  bool Check() const;
};

/// @brief The world-frame pose (body/pose.h) that `camera` sees as the camera-frame root and
/// rotations: the inverse of how SyntheticScene and the tracker express their poses.
Pose worldPoseSeenBy(const Camera& camera, const glm::vec3& root_camera,
                     const std::array<glm::quat, kNumJoints>& rotations);

/// @brief What to draw, and how opaquely.
struct OverlayOptions {
  bool mesh = true;        ///< the shaded body model
  bool skeleton = false;   ///< bones between the 2D joints, joints as dots
  /// The observed silhouette against the model's: agreement, observation only, model only in
  /// three colours. With `mesh`, the agreeing part shows the mesh and the model-only part the
  /// mesh tinted.
  bool silhouette = false;
  float alpha = 0.7f;      ///< opacity of the mesh and the silhouette fills, 0..1 (bones: opaque)

  bool Check() const;
};

/// @brief Colours of the overlay, BGR (OpenCV's order). The body's sides differ so that a
/// front/back confusion shows; everything is brighter and more saturated than skin and clothes.
struct OverlayColours {
  static const cv::Scalar kLeft;          ///< the body's left limbs (mesh and bones)
  static const cv::Scalar kRight;         ///< the right limbs
  static const cv::Scalar kCentre;        ///< torso and head
  static const cv::Scalar kOccluded;      ///< bones and joints of hidden parts
  static const cv::Scalar kAgree;         ///< silhouette: observed and model
  static const cv::Scalar kObservedOnly;  ///< silhouette: observed, not the model
  static const cv::Scalar kModelOnly;     ///< silhouette: the model, not observed
};

/// @brief A picture to blend over a rectangle of a frame.
struct OverlayPatch {
  cv::Rect rect;   ///< frame pixels; empty when there is nothing to draw
  cv::Mat bgr;     ///< CV_8UC3 of rect's size
  cv::Mat alpha;   ///< CV_8U of rect's size, 255 = opaque, 0 = the frame shows
  bool empty() const { return rect.empty(); }
};

/// @brief Draws poses; holds the scratch buffers (posed vertices, the mesh) from frame to frame.
class PoseOverlay {
 public:
  PoseOverlay();

  /// @brief The overlay of `pose` on a frame of camera.intrinsics' size.
  /// @param renderer renders the mesh and the model silhouette; may be null (no mesh then)
  /// @param body the body model the pose names; null: the mesh and the model silhouette are
  ///   left out (the skeleton, when asked for, is still drawn)
  /// @param camera the projection of the pose (fitProjection); its placement is irrelevant
  /// @param observed the observed silhouette (CV_8U, non-zero = person) covering the whole
  ///   frame at any resolution; empty when there is none
  /// @return the patch covering everything drawn (the mesh, the bones, the silhouettes)
  /// @throws std::invalid_argument on invalid options, camera, pose or mask
  OverlayPatch draw(Renderer* renderer, const BodyModel* body, const Camera& camera,
                    const CameraFramePose& pose, const cv::Mat& observed,
                    const OverlayOptions& options);

  /// @brief After draw() with a body: the largest distance (px) between a joint of the posed
  /// body model, projected, and the pose's 2D joint; −1 when no body was posed.
  double jointErrorPx() const { return joint_error_px_; }

 private:
  PosedBody posed_;
  RenderMesh mesh_;
  ShadingOptions shading_;
  double joint_error_px_ = -1.0;
};

/// @brief One line of the status panel.
struct StatusLine {
  std::string text;  ///< ASCII (OpenCV's Hershey fonts)
  cv::Scalar colour; ///< BGR
};

/// @brief The status panel: the lines on a dark translucent box in the top-left corner of a
/// frame of `frame` size, the text scaled with the frame height (legible from 120 rows up; at
/// least 0.3 of the Hershey font's size). Cropped to the frame.
OverlayPatch drawStatusPanel(const std::vector<StatusLine>& lines, cv::Size frame);

}  // namespace mocap
