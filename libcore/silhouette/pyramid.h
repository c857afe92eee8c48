// The silhouette pyramid: per level the mask, its distance transforms, the shape skeleton and
// the weight map of the silhouette distance (DESIGN.md §1.4, eq. 4–7).
#pragma once

#include <vector>

#include <opencv2/core.hpp>

namespace mocap {

/// Which silhouette distance the weight map serves.
enum class SilhouetteDistance {
  kXor,    ///< eq. 4: every mismatched pixel weighs 1
  kWXor,   ///< eq. 5, 6: w = D(S) + α·D(S̄)  (Chen et al.)
  kNwXor,  ///< eq. 7: w = D(S) + α·D(S̄) / (D(S̄) + D(S_sk)), equal weight along the skeleton
};

struct PyramidOptions {
  /// Level sizes, coarse to fine; all of the same aspect ratio (the paper: 80×60, 160×120,
  /// 320×240).
  std::vector<cv::Size> levels = {{80, 60}, {160, 120}, {320, 240}};
  SilhouetteDistance distance = SilhouetteDistance::kNwXor;
  /// α of eq. 6 and 7 (Chen et al. and the paper use 5).
  float core_weight = 5.0f;
  /// Room left around the person's box on each side, as a fraction of the box's larger side.
  float margin = 0.15f;

  bool Check() const;
};

/// One level. The Mats may be headers over memory the caller owns; they must then have the
/// level's size and type (CV_8U masks, CV_32F distances and weights).
struct PyramidLevel {
  cv::Mat mask;           ///< S, 255 inside
  cv::Mat dist_outside;   ///< D(S): 0 inside, distance to S outside
  cv::Mat dist_inside;    ///< D(S̄): 0 outside, distance to the background inside
  cv::Mat skeleton;       ///< S_sk, 255 on the ridge of D(S̄)
  cv::Mat dist_skeleton;  ///< D(S_sk), within the silhouette's box (grown by a pixel), where
                          ///< eq. 7 needs it; width + height beyond
  cv::Mat weight;         ///< w(k) of the chosen distance
  double inside_weight_sum = 0.0;  ///< Σ w(k) over S

  /// Allocates every plane for `size` (for callers that do not supply memory).
  void allocate(cv::Size size);
};

/// The window (in mask pixels) that the levels cover: the person's box grown by the margin and
/// widened or heightened to the levels' aspect ratio, centred on the box. It may reach beyond
/// the mask; what lies outside counts as background.
cv::Rect pyramidWindow(const cv::Rect& person, cv::Size level_aspect, float margin);

/// Resamples the `window` of `mask` (CV_8U, 255 = foreground) to `level.mask`'s size: area
/// averaging when shrinking, bilinear when enlarging, then a threshold at one half.
void resampleWindow(const cv::Mat& mask, const cv::Rect& window, cv::Mat& level_mask);

/// Fills every plane of `level` from `level.mask`.
void computeLevel(PyramidLevel& level, const PyramidOptions& options);

/// Every level of options.levels, coarse to fine, from the `window` of `mask`, in memory of
/// their own (for callers that do not supply it; silpyramid writes into its meta's planes).
std::vector<PyramidLevel> computePyramid(const cv::Mat& mask, const cv::Rect& window,
                                         const PyramidOptions& options);

/// The ridge of the inner distance transform: inside pixels that are a local maximum of
/// `dist_inside` along its gradient (or where the gradient vanishes). Writes 255 / 0.
void shapeSkeleton(const cv::Mat& mask, const cv::Mat& dist_inside, cv::Mat& skeleton);

}  // namespace mocap
