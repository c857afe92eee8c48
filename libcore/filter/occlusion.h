// Which body parts an estimate hides from the camera: DM2's test (DESIGN.md §1.5, eq. 9) — "a part
// whose projection is assigned to no pixel" of the part-ID image of the model in that pose — or,
// beyond the paper, a part of which at least a given share of its projection is hidden.
#pragma once

#include <array>
#include <memory>

#include "body/body_model.h"
#include "render/camera.h"
#include "render/renderer.h"

namespace mocap {

/// @brief Renders part-ID images of a body's poses and says which parts they hide. Owns an
/// OSMesa renderer: use it from one thread at a time.
class OcclusionTest {
 public:
  /// @brief The body, and the camera the poses are seen by; the test renders at `size` (a
  /// coarse image is enough to see whether a part shows at all).
  OcclusionTest(BodyModel body, const Camera& camera, cv::Size size = cv::Size(160, 120));
  ~OcclusionTest();

  /// @brief true for the parts that show on fewer than `min_pixels` pixels, or (with
  /// `hidden_share` below 1) of whose projection at least `hidden_share` is hidden behind
  /// other parts. `hidden_share` 1 is the paper's test: only wholly hidden parts. The same
  /// question as the last call is answered without rendering (a tracked pose often stays on one
  /// pose of the tree for several frames).
  std::array<bool, kNumBodyParts> hiddenParts(const Pose& pose, int min_pixels = 1,
                                              double hidden_share = 1.0);

  const BodyModel& body() const { return body_; }

 private:
  BodyModel body_;
  Camera camera_;
  std::unique_ptr<Renderer> renderer_;  // made on first use, in the calling thread
  PosedBody posed_;
  RenderMesh mesh_;
  // the last call's question and answer
  bool answered_ = false;
  Pose last_pose_;
  int last_min_pixels_ = 0;
  double last_share_ = 0.0;
  std::array<bool, kNumBodyParts> last_hidden_{};
};

}  // namespace mocap
