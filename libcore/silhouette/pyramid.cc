#include "pyramid.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "distance.h"

namespace mocap {

namespace {



}  // namespace

bool PyramidOptions::Check() const {
  if (levels.empty() || levels.size() > 4 || core_weight < 0.0f || margin < 0.0f || margin > 2.0f)
    return false;
  for (const cv::Size& s : levels) {
    if (s.width < 4 || s.height < 4 || s.width > 4096 || s.height > 4096) return false;
    // one aspect ratio for all levels, so that they cover one window
    if (std::abs(s.width * levels[0].height - s.height * levels[0].width) >
        std::max(levels[0].height, s.height))
      return false;
  }
  return true;
}

void PyramidLevel::allocate(cv::Size size) {
  mask.create(size, CV_8U);
  dist_outside.create(size, CV_32F);
  dist_inside.create(size, CV_32F);
  skeleton.create(size, CV_8U);
  dist_skeleton.create(size, CV_32F);
  weight.create(size, CV_32F);
}

cv::Rect pyramidWindow(const cv::Rect& person, cv::Size level_aspect, float margin) {
  if (person.width <= 0 || person.height <= 0) return {};
  const double grow = margin * std::max(person.width, person.height);
  double w = person.width + 2.0 * grow;
  double h = person.height + 2.0 * grow;
  const double aspect = static_cast<double>(level_aspect.width) / level_aspect.height;
  if (w < h * aspect)
    w = h * aspect;
  else
    h = w / aspect;
  const double cx = person.x + person.width / 2.0;
  const double cy = person.y + person.height / 2.0;
  const int iw = std::max(1, static_cast<int>(std::lround(w)));
  const int ih = std::max(1, static_cast<int>(std::lround(h)));
  return {static_cast<int>(std::lround(cx - iw / 2.0)), static_cast<int>(std::lround(cy - ih / 2.0)),
          iw, ih};
}

void resampleWindow(const cv::Mat& mask, const cv::Rect& window, cv::Mat& level_mask) {
  CV_Assert(mask.type() == CV_8U && !level_mask.empty() && level_mask.type() == CV_8U &&
            window.width > 0 && window.height > 0);
  const cv::Rect inside = window & cv::Rect(0, 0, mask.cols, mask.rows);
  cv::Mat crop;
  if (inside == window) {
    crop = mask(window);
  } else {
    crop = cv::Mat::zeros(window.size(), CV_8U);
    if (inside.area() > 0) mask(inside).copyTo(crop(inside - window.tl()));
  }
  const bool shrinking = window.width >= level_mask.cols;
  cv::Mat resized;
  cv::resize(crop, resized, level_mask.size(), 0, 0, shrinking ? cv::INTER_AREA : cv::INTER_LINEAR);
  cv::threshold(resized, level_mask, 127, 255, cv::THRESH_BINARY);
}

void shapeSkeleton(const cv::Mat& mask, const cv::Mat& dist_inside, cv::Mat& skeleton) {
  CV_Assert(mask.type() == CV_8U && dist_inside.type() == CV_32F && mask.size() == dist_inside.size());
  const int w = mask.cols, h = mask.rows;
  skeleton.create(mask.size(), CV_8U);
  // tan(67.5°): beyond it the gradient is taken as axis-aligned, below it as diagonal.
  constexpr float kTan67 = 2.41421356f;
  // Central differences smaller than this are a flat top: the middle of an odd-width ridge.
  constexpr float kFlat = 0.5f;
  // A ridge pixel may be this much below a neighbour across the ridge: the chamfer distances
  // of a staircase contour put the true ridge between pixels. A slope rises by 1 a pixel.
  constexpr float kSlack = 0.3f;
  auto at = [&](int x, int y) -> float {
    return (x < 0 || y < 0 || x >= w || y >= h) ? 0.0f : dist_inside.at<float>(y, x);
  };
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* m = mask.ptr<std::uint8_t>(y);
    const float* d = dist_inside.ptr<float>(y);
    std::uint8_t* out = skeleton.ptr<std::uint8_t>(y);
    for (int x = 0; x < w; ++x) {
      if (!m[x]) {
        out[x] = 0;
        continue;
      }
      const float gx = at(x + 1, y) - at(x - 1, y);
      const float gy = at(x, y + 1) - at(x, y - 1);
      const float ax = std::fabs(gx), ay = std::fabs(gy);
      bool ridge;
      if (ax + ay < kFlat) {
        ridge = true;
      } else {
        int dx, dy;
        if (ax > kTan67 * ay) {
          dx = 1, dy = 0;
        } else if (ay > kTan67 * ax) {
          dx = 0, dy = 1;
        } else {
          dx = 1, dy = (gx > 0) == (gy > 0) ? 1 : -1;
        }
        ridge = d[x] + kSlack >= at(x + dx, y + dy) && d[x] + kSlack >= at(x - dx, y - dy);
      }
      out[x] = ridge ? 255 : 0;
    }
  }
}

void computeLevel(PyramidLevel& level, const PyramidOptions& options) {
  const cv::Mat& mask = level.mask;
  CV_Assert(mask.type() == CV_8U && !mask.empty());
  const cv::Size size = mask.size();
  const float far = static_cast<float>(size.width + size.height);
  const float alpha = options.core_weight;
  const bool xor_only = options.distance == SilhouetteDistance::kXor;

  // D(S) and D(S̄) in one pair of passes; the skeleton and D(S_sk) matter only inside the
  // silhouette: work on its box grown by one pixel (a ring of background), a small part of the
  // window.
  const cv::Rect box = cv::boundingRect(mask);
  level.skeleton.setTo(0);
  level.dist_skeleton.setTo(far);
  if (box.area() == 0) {
    level.dist_outside.setTo(far);
    level.dist_inside.setTo(0.0f);
    level.weight.setTo(xor_only ? 1.0f : far);
    level.inside_weight_sum = 0.0;
    return;
  }
  const cv::Rect roi =
      cv::Rect(box.x - 1, box.y - 1, box.width + 2, box.height + 2) & cv::Rect(cv::Point(), size);

  // One two-sided transform: outside pixels hold D(S), inside ones D(S̄); split it.
  distanceToOtherClass(mask, level.dist_inside, far);
  level.dist_inside.copyTo(level.dist_outside);
  level.dist_outside.setTo(0.0f, mask);
  cv::Mat outside;
  cv::bitwise_not(mask, outside);
  level.dist_inside.setTo(0.0f, outside);

  cv::Mat skeleton = level.skeleton(roi);
  shapeSkeleton(mask(roi), level.dist_inside(roi), skeleton);
  cv::Mat dist_skeleton = level.dist_skeleton(roi);
  distanceToSeeds(skeleton, dist_skeleton, far);  // D(S_sk)

  // Outside the box only D(S) counts: w = D(S) (eq. 6, 7) or 1 (eq. 4).
  if (xor_only)
    level.weight.setTo(1.0f);
  else
    level.dist_outside.copyTo(level.weight);
  double inside_sum = 0.0;
  for (int y = roi.y; y < roi.y + roi.height; ++y) {
    const std::uint8_t* m = mask.ptr<std::uint8_t>(y);
    const float* d_out = level.dist_outside.ptr<float>(y);
    const float* d_in = level.dist_inside.ptr<float>(y);
    const float* d_sk = level.dist_skeleton.ptr<float>(y);
    float* w = level.weight.ptr<float>(y);
    float row_sum = 0.0f;
    for (int x = roi.x; x < roi.x + roi.width; ++x) {
      if (options.distance == SilhouetteDistance::kWXor) {
        w[x] = d_out[x] + alpha * d_in[x];  // eq. 6
      } else if (options.distance == SilhouetteDistance::kNwXor) {
        // eq. 7; outside S, D(S̄) = 0 and the inner term vanishes
        w[x] = d_out[x] + (d_in[x] > 0.0f ? alpha * d_in[x] / (d_in[x] + d_sk[x]) : 0.0f);
      }
      if (m[x]) row_sum += w[x];
    }
    inside_sum += row_sum;
  }
  level.inside_weight_sum = inside_sum;
}

std::vector<PyramidLevel> computePyramid(const cv::Mat& mask, const cv::Rect& window,
                                         const PyramidOptions& options) {
  std::vector<PyramidLevel> levels(options.levels.size());
  for (std::size_t l = 0; l < levels.size(); ++l) {
    levels[l].allocate(options.levels[l]);
    resampleWindow(mask, window, levels[l].mask);
    computeLevel(levels[l], options);
  }
  return levels;
}

}  // namespace mocap
