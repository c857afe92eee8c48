// A synthetic scene with ground truth: a body performing a motion in front of a background,
// seen by a camera, with the imperfections a real camera adds. mocapsrc renders it; the tests and
// benchmarks measure every later stage against the truth it returns.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>
#include <opencv2/core.hpp>

#include "body/body_model.h"
#include "mocap/motion.h"
#include "render/camera.h"
#include "render/renderer.h"

namespace mocap {

/// @brief What makes a rendered frame look like a camera's rather than a perfect rendering.
struct SceneOptions {
  /// Motion time per second of video: 0.5 plays the clip at half speed.
  double speed = 1.0;
  /// Play the clip again when it ends (otherwise the scene ends with it).
  bool loop = false;
  /// Standard deviation of the Gaussian noise added to each 8-bit channel.
  float sensor_noise = 0.0f;
  /// Loose clothing: vertices move in and out along their normals by up to about this many mm,
  /// smoothly over the body and over time, so the silhouette's outline wobbles.
  float clothing_jitter = 0.0f;
  /// Lighting changes: the whole image's brightness drifts by up to ± this fraction, slowly
  /// (periods of 5 to 13 s), as when clouds pass.
  float lighting = 0.0f;
  /// Seconds of the empty background before the motion starts (the person steps in after the
  /// background has been learnt, as a user of the real thing would).
  double lead_in = 0.0;
  /// Seeds the noise, the jitter and the lighting: one seed, one video.
  std::uint32_t seed = 0;

  bool Check() const;
};

/// @brief The truth about one frame, in the conventions of the pose meta.
struct SceneTruth {
  bool present = false;      ///< false during the lead-in: nobody in view, the rest is empty
  double motion_time = 0.0;  ///< seconds into the clip
  Pose pose;                 ///< world frame (body/pose.h)
  JointTransforms world;     ///< forward kinematics of `pose`
  glm::vec3 root_camera{0.0f};                 ///< Hips, mm, camera frame
  std::array<glm::quat, kNumJoints> rotations; ///< local; the root's relative to the camera frame
  std::array<glm::vec3, kNumJoints> joints_camera{};  ///< mm, camera frame
  std::array<glm::vec2, kNumJoints> joints_image{};   ///< pixels of the rendered frame
  std::array<bool, kNumBodyParts> part_visible{};     ///< covers a pixel of the part-ID image
  std::uint32_t joint_visible = 0;  ///< bit j: joint j in the image and its body part visible
};

/// @brief Renders a body performing a motion over a background (see the header).
class SyntheticScene {
 public:
  /// @brief The scene; `background` is an RGB image of any size (it is stretched to each
  /// frame's size), or empty for mid-grey. Throws std::invalid_argument on bad options or an
  /// empty motion.
  SyntheticScene(BodyModel body, Motion motion, cv::Mat background, const SceneOptions& options);

  const BodyModel& body() const { return body_; }
  const Motion& motion() const { return motion_; }
  const SceneOptions& options() const { return options_; }

  /// @brief Seconds of video: the lead-in and the clip at this speed (infinite when looping).
  double duration() const;

  /// @brief The frame `frame_index` at video time `time` (seconds): an RGB image (CV_8UC3, R, G, B
  /// byte order) of the camera's size, and its truth. Deterministic for a given seed, index and
  /// time. Returns false (and renders nothing) past the end of a clip that does not loop.
  bool render(double time, std::uint64_t frame_index, const Camera& camera, Renderer& renderer,
              cv::Mat& rgb, SceneTruth& truth);

 private:
  void jitter(double time, PosedBody& posed) const;
  void composite(double time, std::uint64_t frame_index, cv::Size size, const cv::Mat* shaded,
                 cv::Mat& rgb);
  const cv::Mat& backgroundFor(cv::Size size);

  BodyModel body_;
  Motion motion_;
  cv::Mat background_source_;   // RGB, as given
  cv::Mat background_;          // RGB, at the size of the last frame
  SceneOptions options_;
  std::vector<float> jitter_phase_;  // per vertex: where it sits in the wobble
  std::vector<std::int16_t> noise_;  // unit Gaussian samples × 256, shared by all frames
  std::array<double, 2> light_phase_{};  // of the two slow waves of the lighting
  PosedBody posed_;
  RenderMesh mesh_;
  ShadingOptions shading_;
};

}  // namespace mocap
