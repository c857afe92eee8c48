#include "occlusion.h"

namespace mocap {

OcclusionTest::OcclusionTest(BodyModel body, const Camera& camera, cv::Size size)
    : body_(std::move(body)), camera_(camera.scaled(size.width, size.height)) {
  mesh_.triangles = body_.triangles;
  mesh_.triangle_parts = body_.triangle_parts;
}

OcclusionTest::~OcclusionTest() = default;

std::array<bool, kNumBodyParts> OcclusionTest::hiddenParts(const Pose& pose, int min_pixels) {
  if (!renderer_) renderer_ = std::make_unique<Renderer>();
  poseBody(body_, pose, posed_);
  mesh_.vertices = posed_.vertices;
  const std::array<bool, kNumBodyParts> visible =
      visibleParts(renderer_->renderPartIds(mesh_, camera_), min_pixels);
  std::array<bool, kNumBodyParts> hidden;
  for (int p = 0; p < kNumBodyParts; ++p) hidden[p] = !visible[p];
  return hidden;
}

}  // namespace mocap
