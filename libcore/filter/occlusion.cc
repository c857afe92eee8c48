#include "occlusion.h"

#include <algorithm>
#include <stdexcept>

namespace mocap {

OcclusionTest::OcclusionTest(BodyModel body, const Camera& camera, cv::Size size)
    : body_(std::move(body)), camera_(camera.scaled(size.width, size.height)) {
  mesh_.triangles = body_.triangles;
  mesh_.triangle_parts = body_.triangle_parts;
}

OcclusionTest::~OcclusionTest() = default;

std::array<bool, kNumBodyParts> OcclusionTest::hiddenParts(const Pose& pose, int min_pixels,
                                                           double hidden_share) {
  if (!(hidden_share > 0.0 && hidden_share <= 1.0))
    throw std::invalid_argument("OcclusionTest: hidden_share must be in (0, 1]");
  if (!renderer_) renderer_ = std::make_unique<Renderer>();
  poseBody(body_, pose, posed_);
  mesh_.vertices = posed_.vertices;
  const std::array<int, kNumBodyParts> seen = partPixelCounts(renderer_->renderPartIds(mesh_, camera_));
  std::array<int, kNumBodyParts> covered{};
  if (hidden_share < 1.0) covered = partCoverageCounts(renderer_->renderPartCoverage(mesh_, camera_));
  std::array<bool, kNumBodyParts> hidden;
  for (int p = 0; p < kNumBodyParts; ++p)
    hidden[p] = seen[p] < std::max(min_pixels, 1) ||
                (hidden_share < 1.0 && seen[p] <= (1.0 - hidden_share) * covered[p]);
  return hidden;
}

}  // namespace mocap
