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
  if (answered_ && min_pixels == last_min_pixels_ && hidden_share == last_share_ && pose.root == last_pose_.root &&
      pose.rotations == last_pose_.rotations)
    return last_hidden_;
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
  answered_ = true;
  last_pose_ = pose;
  last_min_pixels_ = min_pixels;
  last_share_ = hidden_share;
  last_hidden_ = hidden;
  return hidden;
}

}  // namespace mocap
