#include "observation.h"

#include <algorithm>

#include <opencv2/imgproc.hpp>

namespace mocap {

ObservedLevel::ObservedLevel(const cv::Mat& mask, const cv::Mat& weight, const cv::Rect2d& window, cv::Size working) {
  assign(mask, weight, window, working);
}

void ObservedLevel::assign(const cv::Mat& mask, const cv::Mat& weight, const cv::Rect2d& window, cv::Size working) {
  CV_Assert(mask.type() == CV_8U && weight.type() == CV_32F && mask.size() == weight.size());
  width_ = mask.cols;
  height_ = mask.rows;
  // The level's pixels whose centres the frame shows (a level pixel u is working pixel
  // window.x + (u + ½)·window.width / width − ½), and whether the frame reaches beyond each edge.
  cv::Rect seen(0, 0, width_, height_);
  charged_ = {1, 1, 1, 1};
  if (!working.empty() && window.width > 0 && window.height > 0) {
    const double kx = window.width / width_, ky = window.height / height_;
    const auto first = [](double origin, double k, int n) {  // the first level pixel at or after working −½
      return std::clamp(static_cast<int>(std::ceil(-origin / k - 0.5)), 0, n);
    };
    const auto end = [](double origin, double k, double size, int n) {  // one past the last before size −½
      return std::clamp(static_cast<int>(std::ceil((size - origin) / k - 0.5)), 0, n);
    };
    const int x0 = first(window.x, kx, width_), x1 = end(window.x, kx, working.width, width_);
    const int y0 = first(window.y, ky, height_), y1 = end(window.y, ky, working.height, height_);
    seen = cv::Rect(x0, y0, std::max(0, x1 - x0), std::max(0, y1 - y0));
    charged_ = {window.y > 0.0, window.y + window.height < working.height, window.x > 0.0,
                window.x + window.width < working.width};
  }
  inside_sum_ = 0.0;
  area_ = 0;
  box_ = cv::Rect();
  centroid_ = cv::Point2d();
  // every element is written below: a level of the size before reuses its memory untouched
  prefix_.resize(static_cast<size_t>(height_) * (width_ + 1));
  double sx = 0, sy = 0;
  int x0 = width_, y0 = height_, x1 = -1, y1 = -1;
  for (int y = 0; y < height_; ++y) {
    const std::uint8_t* m = mask.ptr<std::uint8_t>(y);
    const float* w = weight.ptr<float>(y);
    double* p = &prefix_[static_cast<size_t>(y) * (width_ + 1)];
    double acc = 0.0;
    p[0] = 0.0;
    const bool row_seen = y >= seen.y && y < seen.y + seen.height;
    for (int x = 0; x < width_; ++x) {
      if (!row_seen || x < seen.x || x >= seen.x + seen.width) {
        // beyond the frame: nothing is seen there, the person or not
      } else if (m[x]) {
        acc -= w[x];
        inside_sum_ += w[x];
        ++area_;
        sx += x;
        sy += y;
        x0 = std::min(x0, x), x1 = std::max(x1, x);
        y0 = std::min(y0, y), y1 = std::max(y1, y);
      } else {
        acc += w[x];
      }
      p[x + 1] = acc;
    }
  }
  if (area_ > 0) {
    box_ = cv::Rect(x0, y0, x1 - x0 + 1, y1 - y0 + 1);
    centroid_ = cv::Point2d(sx / area_, sy / area_);
  }
  // the largest weight on the edge, outside the silhouette, where the frame shows it
  float edge = 0.0f;
  const auto consider = [&](int x, int y) {
    if (seen.contains(cv::Point(x, y)) && !mask.at<std::uint8_t>(y, x)) edge = std::max(edge, weight.at<float>(y, x));
  };
  for (int x = 0; x < width_; ++x) {
    consider(x, 0);
    consider(x, height_ - 1);
  }
  for (int y = 0; y < height_; ++y) {
    consider(0, y);
    consider(width_ - 1, y);
  }
  outside_weight_ = edge > 0.0f ? edge : 1.0f;
}

double spanBeyondLevel(const ObservedLevel& level, int v0, int v1, int u0, int u1, double* outside_pixels) {
  const int w = level.width(), h = level.height();
  const int above = level.chargedAbove(), below = level.chargedBelow();
  const int left = level.chargedLeft(), right = level.chargedRight();
  const int cu0 = std::max(u0, 0), cu1 = std::min(u1, w);
  const int cv0 = std::max(v0, 0), cv1 = std::min(v1, h);
  // the span's pixels left and right of the level, and its rows above, within and below it
  const int length = u1 - u0;
  const int beyond_left = std::clamp(-u0, 0, length), beyond_right = std::clamp(u1 - w, 0, length);
  const int rows_in = std::max(0, cv1 - cv0);
  const int charged_length = length - (1 - left) * beyond_left - (1 - right) * beyond_right;
  *outside_pixels +=
      (above * std::clamp(-v0, 0, v1 - v0) + below * std::clamp(v1 - std::max(v0, h), 0, v1 - v0)) * charged_length +
      rows_in * (left * beyond_left + right * beyond_right);
  double sum = 0.0;
  if (cu1 > cu0)
    for (int v = cv0; v < cv1; ++v) sum += level.rowSum(v, cu0, cu1);
  return sum;
}

Observation observeMask(const cv::Mat& mask, const PyramidOptions& options) {
  Observation obs;
  obs.working = mask.size();
  obs.person = cv::boundingRect(mask);
  if (obs.person.area() == 0) return obs;
  obs.blobs = 1;
  const cv::Rect window = pyramidWindow(obs.person, options.levels[0], options.margin);
  obs.window = window;
  for (const PyramidLevel& level : computePyramid(mask, window, options))
    obs.levels.emplace_back(level.mask, level.weight, obs.window, obs.working);
  return obs;
}

ObservedPlacement ObservedPlacement::make(const Camera& tree_camera, const glm::vec3& root_world,
                                           const Placement& placement, cv::Size working) {
  ObservedPlacement o;
  o.root_canonical = tree_camera.toCamera(root_world);
  const glm::vec2 root_pixel = tree_camera.projectCamera(o.root_canonical);
  const cv::Point2d root_observed = placement.apply(cv::Point2d(root_pixel.x, root_pixel.y));
  const double depth = o.root_canonical.z / placement.scale;
  o.observer = tree_camera;
  o.observer.intrinsics.width = working.width;
  o.observer.intrinsics.height = working.height;
  o.observer.intrinsics.cx = (working.width - 1) * 0.5f;
  o.observer.intrinsics.cy = (working.height - 1) * 0.5f;
  const PinholeIntrinsics& k = o.observer.intrinsics;
  o.root_camera = glm::vec3(static_cast<float>((root_observed.x - k.cx) * depth / k.fx),
                            static_cast<float>((root_observed.y - k.cy) * depth / k.fy), static_cast<float>(depth));
  return o;
}

LevelMap LevelMap::make(const Placement& placement, cv::Size tree_size, cv::Size canonical,
                        const Observation& observation, int level) {
  const ObservedLevel& obs = observation.levels[level];
  // tree level pixel -> canonical working pixel: p = k_t·u + c_t (pixel centres)
  const double ktx = static_cast<double>(canonical.width) / tree_size.width;
  const double kty = static_cast<double>(canonical.height) / tree_size.height;
  const double ctx = 0.5 * ktx - 0.5, cty = 0.5 * kty - 0.5;
  // observed working pixel -> observed level pixel: u = k_o·(p − window) + c_o
  const double kox = obs.width() / observation.window.width;
  const double koy = obs.height() / observation.window.height;
  const double cox = 0.5 * kox - 0.5, coy = 0.5 * koy - 0.5;
  LevelMap m;
  m.ax = kox * placement.scale * ktx;
  m.ay = koy * placement.scale * kty;
  m.bx = kox * (placement.scale * ctx + placement.dx - observation.window.x) + cox;
  m.by = koy * (placement.scale * cty + placement.dy - observation.window.y) + coy;
  return m;
}

}  // namespace mocap
