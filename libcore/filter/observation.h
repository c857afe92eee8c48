// What the tracker sees in a frame: the silhouette pyramid's weight maps, prepared so that a
// model silhouette stored as run-length spans is compared with them in O(spans) (DESIGN.md §1.4,
// eq. 3-7).
//
// With V(k) = w(k) outside the observed silhouette S_i and −w(k) inside, the weighted XOR of a
// model silhouette S_m is
//     Σ_k w(k)·[S_i(k) ≠ S_m(k)] = Σ_{k∈S_i} w(k) + Σ_{k∈S_m} V(k),
// a constant plus a sum over the model's pixels only; with row prefix sums of V each span of S_m
// costs two lookups.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include <glm/glm.hpp>

#include "render/camera.h"
#include "silhouette/pyramid.h"
#include "tree/span_code.h"

namespace mocap {

/// One pyramid level, ready for span sums.
class ObservedLevel {
 public:
  ObservedLevel() = default;
  /// @brief From a level's mask (CV_8U, 255 inside) and weight map (CV_32F), both of the level's
  /// size. A model pixel beyond the level's edges costs the largest weight on the edge: it is
  /// outside the observed silhouette, at least as far from it as the edge.
  ///
  /// With the level's `window` (working pixels) and the `working` frame's size, the parts of the
  /// window beyond the frame — where the person may be, unseen — cost nothing: a model pixel
  /// there, or beyond an edge of the level that lies outside the frame, neither matches nor
  /// misses. Without them the whole level is in the frame.
  ObservedLevel(const cv::Mat& mask, const cv::Mat& weight, const cv::Rect2d& window = {},
                cv::Size working = {});
  /// @brief The same for a new frame, in the memory of the last when the size is the same (a
  /// stream's levels are: 0.8 MB of sums a frame at the default sizes).
  void assign(const cv::Mat& mask, const cv::Mat& weight, const cv::Rect2d& window = {}, cv::Size working = {});

  int width() const { return width_; }
  int height() const { return height_; }
  /// Σ w over the observed silhouette: the cost of a model that covers nothing.
  double insideSum() const { return inside_sum_; }
  /// What a model pixel beyond the level's edges costs (beyond an edge in the frame).
  float outsideWeight() const { return outside_weight_; }
  /// Whether the level's top, bottom, left and right edges are in the frame (1) or beyond it
  /// (0): whether a model pixel beyond that edge is charged outsideWeight().
  int chargedAbove() const { return charged_[0]; }
  int chargedBelow() const { return charged_[1]; }
  int chargedLeft() const { return charged_[2]; }
  int chargedRight() const { return charged_[3]; }
  /// Σ V(x) for x in [x0, x1) of `row` (0 ≤ x0 ≤ x1 ≤ width, 0 ≤ row < height).
  double rowSum(int row, int x0, int x1) const {
    const double* p = &prefix_[static_cast<size_t>(row) * (width_ + 1)];
    return p[x1] - p[x0];
  }
  /// Foreground pixels of the observed silhouette.
  int area() const { return area_; }
  /// The observed silhouette's box in level pixels (empty when there is none).
  cv::Rect box() const { return box_; }
  /// The observed silhouette's centroid in level pixels.
  cv::Point2d centroid() const { return centroid_; }

 private:
  int width_ = 0, height_ = 0;
  std::vector<double> prefix_;  // (width + 1) per row: prefix_[x] = Σ_{x' < x} V(x')
  cv::Point2d centroid_;
  double inside_sum_ = 0.0;
  float outside_weight_ = 0.0f;
  std::array<int, 4> charged_{1, 1, 1, 1};
  int area_ = 0;
  cv::Rect box_;
};

/// The observation of a frame: the levels, coarse to fine, and where their window lies.
struct Observation {
  std::vector<ObservedLevel> levels;
  cv::Rect2d window;       ///< in working-resolution pixels
  cv::Size working;        ///< the working resolution (the silhouette mask's size)
  cv::Rect person;         ///< the person's box in working pixels
  int blobs = 0;           ///< separate foreground blobs (several people when > 1)

  bool empty() const { return levels.empty() || person.area() <= 0; }
};

/// @brief What silpyramid attaches, computed here from a working-resolution mask (CV_8U, 255 =
/// person): the window around its box, each level's mask and weights. For tests and benchmarks
/// that run without GStreamer.
Observation observeMask(const cv::Mat& mask, const PyramidOptions& options = PyramidOptions());

/// @brief Maps canonical working pixels (the tree's 320×240 frame) onto observed working pixels:
/// p_obs = scale·p_can + offset (pixel centres).
struct Placement {
  double scale = 1.0;
  double dx = 0.0, dy = 0.0;

  cv::Point2d apply(const cv::Point2d& canonical) const {
    return {scale * canonical.x + dx, scale * canonical.y + dy};
  }
};

/// @brief Where a pose the tree's camera sees in the canonical frame is in the observing camera,
/// for a placement: the body s times larger is s times closer, its root where the placement
/// puts the root's pixel. The observing camera has the tree camera's focal length, centred on the
/// working frame. A point's position relative to the root is kept: each point is then seen in
/// perspective from where the person is, off the axis as much as they are.
struct ObservedPlacement {
  Camera observer;
  glm::vec3 root_canonical{0.0f};  ///< the root in the tree camera's frame (mm)
  glm::vec3 root_camera{0.0f};     ///< and in the observing camera's (mm)
  /// A point of the tree camera's frame (mm) in the observing camera's.
  glm::vec3 toObserved(const glm::vec3& canonical) const { return root_camera + (canonical - root_canonical); }
  /// And back.
  glm::vec3 toCanonical(const glm::vec3& observed) const { return root_canonical + (observed - root_camera); }
  static ObservedPlacement make(const Camera& tree_camera, const glm::vec3& root_world, const Placement& placement,
                                cv::Size working);
};

/// @brief The affine map from a tree level's pixels (a canonical frame of `tree_size`, e.g.
/// 80×60 for the 320×240 canonical frame) to an observed level's pixels, for a placement:
/// u_obs = ax·u_tree + bx, v_obs = ay·v_tree + by (pixel centres).
struct LevelMap {
  double ax = 1.0, ay = 1.0, bx = 0.0, by = 0.0;
  static LevelMap make(const Placement& placement, cv::Size tree_size, cv::Size canonical,
                       const Observation& observation, int level);
};

/// @brief The part of mappedDistance for a run of observed rows [v0, v1) and columns [u0, u1)
/// that reaches beyond `level`: returns the sum over the pixels within it, and adds to
/// `*outside_pixels` the charged pixels beyond it. Out of line: the runs within the level, nearly
/// all of them, keep mappedDistance's loop small enough to be inlined into its caller.
double spanBeyondLevel(const ObservedLevel& level, int v0, int v1, int u0, int u1, double* outside_pixels);

/// @brief Σ_k w(k)·[S_i(k) ≠ S_m(k)] / |W| for a model silhouette given as spans of rows at a
/// tree level, mapped onto `level` by `map`: the normalised weighted XOR of eq. 4-7. `for_each`
/// calls its argument with (row, x0, x1) for every run of the model silhouette. Always inlined,
/// like the span decoder it is used with (tree/span_code.h), into its caller.
template <class ForEachSpan>
MOCAP_SPANCODE_INLINE double mappedDistance(const ObservedLevel& level, const LevelMap& map, ForEachSpan&& for_each) {
  double sum = level.insideSum();
  double outside_pixels = 0.0;  // beyond an edge in the frame
  const int w = level.width(), h = level.height();
  // Tree pixel u covers [u − ½, u + ½); an observed pixel belongs to the model when its centre
  // falls inside: the observed pixels c with ax·(u − ½) + bx ≤ c < ax·(u + ½) + bx, i.e.
  // c from ceil(ax·(u − ½) + bx).
  const double row_origin = map.by - 0.5 * map.ay, col_origin = map.bx - 0.5 * map.ax;
  for_each([&](int row, int x0, int x1) {
    const int v0 = static_cast<int>(std::ceil(map.ay * row + row_origin));
    const int v1 = static_cast<int>(std::ceil(map.ay * (row + 1) + row_origin));
    const int u0 = static_cast<int>(std::ceil(map.ax * x0 + col_origin));
    const int u1 = static_cast<int>(std::ceil(map.ax * x1 + col_origin));
    if (v1 <= v0 || u1 <= u0) return;
    if (v0 >= 0 && v1 <= h && u0 >= 0 && u1 <= w) {  // the span within the level: the usual case
      for (int v = v0; v < v1; ++v) sum += level.rowSum(v, u0, u1);
      return;
    }
    sum += spanBeyondLevel(level, v0, v1, u0, u1, &outside_pixels);
  });
  sum += outside_pixels * level.outsideWeight();
  return sum / (static_cast<double>(w) * h);
}

}  // namespace mocap
