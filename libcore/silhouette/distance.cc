#include "distance.h"

#include <algorithm>
#include <cstdint>
#include <vector>

namespace mocap {

namespace {

// Borgefors' optimal 3×3 chamfer weights for the Euclidean distance, rounded as OpenCV's
// DIST_MASK_3 rounds them. Distances come out within about 4.5% of the true ones (low along
// the axes, high near 22.5°); eq. 7's ratio does not care about the scale.
constexpr float kA = 0.955f;   // to an edge neighbour
constexpr float kB = 1.3693f;  // to a corner neighbour
constexpr float kInf = 1e30f;

// The distance pixel p (class mp) gets through neighbour q (class mq, distance dq) a step w
// away. Two-sided: a neighbour of the other class is at w, one of the same class passes its own
// distance on. Seeds: every neighbour passes its distance on (seeds hold 0).
template <bool kTwoSided>
inline float through(std::uint8_t mp, std::uint8_t mq, float dq, float w) {
  if constexpr (kTwoSided)
    return (mp == mq ? dq : 0.0f) + w;
  else
    return dq + w;
}

// One pass over row `y` from the row `y - step` (step = +1 forward, -1 backward): the three
// neighbours of the other row, then the neighbour before in the scan direction.
template <bool kTwoSided>
void passRow(const std::uint8_t* m, const std::uint8_t* m_other, const float* d_other, float* d,
             int w, bool forward, std::vector<float>& scratch) {
  float* best = scratch.data();
  if (m_other) {
    // the row above (forward) or below (backward): x-1 and x+1 at b, x at a
    best[0] = std::min(through<kTwoSided>(m[0], m_other[0], d_other[0], kA),
                       w > 1 ? through<kTwoSided>(m[0], m_other[1], d_other[1], kB) : kInf);
    for (int x = 1; x < w - 1; ++x) {
      const float left = through<kTwoSided>(m[x], m_other[x - 1], d_other[x - 1], kB);
      const float mid = through<kTwoSided>(m[x], m_other[x], d_other[x], kA);
      const float right = through<kTwoSided>(m[x], m_other[x + 1], d_other[x + 1], kB);
      best[x] = std::min(std::min(left, mid), right);
    }
    if (w > 1)
      best[w - 1] = std::min(through<kTwoSided>(m[w - 1], m_other[w - 1], d_other[w - 1], kA),
                             through<kTwoSided>(m[w - 1], m_other[w - 2], d_other[w - 2], kB));
    for (int x = 0; x < w; ++x) d[x] = std::min(d[x], best[x]);
  }
  // along the row: a sequential scan
  if (forward) {
    for (int x = 1; x < w; ++x) d[x] = std::min(d[x], through<kTwoSided>(m[x], m[x - 1], d[x - 1], kA));
  } else {
    for (int x = w - 2; x >= 0; --x)
      d[x] = std::min(d[x], through<kTwoSided>(m[x], m[x + 1], d[x + 1], kA));
  }
}

template <bool kTwoSided>
void chamfer(const cv::Mat& mask, cv::Mat& dist) {
  const int w = mask.cols, h = mask.rows;
  std::vector<float> scratch(static_cast<size_t>(w));
  for (int y = 0; y < h; ++y)
    passRow<kTwoSided>(mask.ptr<std::uint8_t>(y), y > 0 ? mask.ptr<std::uint8_t>(y - 1) : nullptr,
                       y > 0 ? dist.ptr<float>(y - 1) : nullptr, dist.ptr<float>(y), w, true,
                       scratch);
  for (int y = h - 1; y >= 0; --y)
    passRow<kTwoSided>(mask.ptr<std::uint8_t>(y),
                       y < h - 1 ? mask.ptr<std::uint8_t>(y + 1) : nullptr,
                       y < h - 1 ? dist.ptr<float>(y + 1) : nullptr, dist.ptr<float>(y), w, false,
                       scratch);
}

}  // namespace

void distanceToOtherClass(const cv::Mat& mask, cv::Mat& dist, float far) {
  CV_Assert(mask.type() == CV_8U && !mask.empty());
  dist.create(mask.size(), CV_32F);
  const int inside = cv::countNonZero(mask);
  if (inside == 0 || inside == static_cast<int>(mask.total())) {
    dist.setTo(far);  // one class only: nothing to measure to
    return;
  }
  dist.setTo(kInf);
  chamfer<true>(mask, dist);
}

void distanceToSeeds(const cv::Mat& seeds, cv::Mat& dist, float far) {
  CV_Assert(seeds.type() == CV_8U && !seeds.empty());
  dist.create(seeds.size(), CV_32F);
  if (cv::countNonZero(seeds) == 0) {
    dist.setTo(far);
    return;
  }
  dist.setTo(kInf);
  dist.setTo(0.0f, seeds);
  chamfer<false>(seeds, dist);
}

}  // namespace mocap
