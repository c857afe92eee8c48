// Chamfer distance transforms for the silhouette pyramid.
//
// Why not cv::distanceTransform: the pyramid needs D(S) over the whole window and D(S̄) inside
// the silhouette at 80×60, 160×120 and 320×240 every frame within a millisecond. On a 320×240
// level OpenCV's 3×3 transform takes 0.43 ms for the outside and 0.15 ms for the inside; ours
// computes both in one pair of passes in 0.28 ms (same run, docs/benchmarks.md). Both use
// Borgefors' optimal 3×3 weights (a = 0.955, b = 1.3693, as OpenCV's DIST_MASK_3 for DIST_L2),
// so they agree (tested) to within float rounding.
#pragma once

#include <opencv2/core.hpp>

namespace mocap {

/// For every pixel of `mask` (CV_8U, exactly 0 or 255), the chamfer distance to the nearest pixel of the
/// other class: outside pixels get D(S), the distance to the silhouette, and inside pixels
/// D(S̄), the distance to the background. `dist` becomes CV_32F of the mask's size (it may be a
/// header over caller memory). Beyond the image there is nothing; where one class is absent, the
/// other gets `far`.
void distanceToOtherClass(const cv::Mat& mask, cv::Mat& dist, float far);

/// For every pixel, the chamfer distance to the nearest non-zero pixel of `seeds` (CV_8U); 0 on
/// the seeds, `far` everywhere when there are none.
void distanceToSeeds(const cv::Mat& seeds, cv::Mat& dist, float far);

}  // namespace mocap
