#include "observation.h"

#include <opencv2/imgproc.hpp>

namespace mocap {

ObservedLevel::ObservedLevel(const cv::Mat& mask, const cv::Mat& weight) { assign(mask, weight); }

void ObservedLevel::assign(const cv::Mat& mask, const cv::Mat& weight) {
  CV_Assert(mask.type() == CV_8U && weight.type() == CV_32F && mask.size() == weight.size());
  width_ = mask.cols;
  height_ = mask.rows;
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
    for (int x = 0; x < width_; ++x) {
      if (m[x]) {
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
  // the largest weight on the edge, outside the silhouette
  float edge = 0.0f;
  for (int x = 0; x < width_; ++x) {
    if (!mask.at<std::uint8_t>(0, x)) edge = std::max(edge, weight.at<float>(0, x));
    if (!mask.at<std::uint8_t>(height_ - 1, x)) edge = std::max(edge, weight.at<float>(height_ - 1, x));
  }
  for (int y = 0; y < height_; ++y) {
    if (!mask.at<std::uint8_t>(y, 0)) edge = std::max(edge, weight.at<float>(y, 0));
    if (!mask.at<std::uint8_t>(y, width_ - 1)) edge = std::max(edge, weight.at<float>(y, width_ - 1));
  }
  outside_weight_ = edge > 0.0f ? edge : 1.0f;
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
    obs.levels.emplace_back(level.mask, level.weight);
  return obs;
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
