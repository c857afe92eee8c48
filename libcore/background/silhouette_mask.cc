#include "silhouette_mask.h"

#include <algorithm>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "background_model.h"

namespace mocap {

namespace {

cv::Mat disk(int radius) {
  return cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * radius + 1, 2 * radius + 1));
}

bool touchesBorder(const int* stat, cv::Size size) {
  return stat[cv::CC_STAT_LEFT] == 0 || stat[cv::CC_STAT_TOP] == 0 ||
         stat[cv::CC_STAT_LEFT] + stat[cv::CC_STAT_WIDTH] == size.width ||
         stat[cv::CC_STAT_TOP] + stat[cv::CC_STAT_HEIGHT] == size.height;
}

}  // namespace

bool MaskCleanupOptions::Check() const {
  return open_radius >= 0 && close_radius >= 0 && min_area >= 0 && max_hole_area >= 0;
}

SilhouetteSummary extractSilhouette(const cv::Mat& classes, const MaskCleanupOptions& options,
                                    cv::Mat& mask) {
  CV_Assert(classes.type() == CV_8U && options.Check());
  const cv::Size size = classes.size();
  mask.create(size, CV_8U);
  cv::compare(classes, static_cast<int>(PixelClass::kForeground), mask, cv::CMP_EQ);
  if (options.open_radius > 0) cv::morphologyEx(mask, mask, cv::MORPH_OPEN, disk(options.open_radius));
  if (options.close_radius > 0)
    cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, disk(options.close_radius));

  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  std::vector<std::uint8_t> keep(static_cast<size_t>(n), 0);
  for (int i = 1; i < n; ++i) keep[i] = stats.at<int>(i, cv::CC_STAT_AREA) >= options.min_area;

  // The kept blobs; then the small holes inside them, found as components of the background
  // that do not reach the border.
  for (int y = 0; y < size.height; ++y) {
    const int* lab = labels.ptr<int>(y);
    std::uint8_t* m = mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < size.width; ++x) m[x] = keep[lab[x]] ? 255 : 0;
  }
  if (options.max_hole_area > 0) {
    cv::Mat background, hole_labels, hole_stats, hole_centroids;
    cv::bitwise_not(mask, background);
    const int nh = cv::connectedComponentsWithStats(background, hole_labels, hole_stats,
                                                    hole_centroids, 4, CV_32S);
    std::vector<std::uint8_t> fill(static_cast<size_t>(nh), 0);
    bool any = false;
    for (int i = 1; i < nh; ++i) {
      const int* st = hole_stats.ptr<int>(i);
      fill[i] = st[cv::CC_STAT_AREA] <= options.max_hole_area && !touchesBorder(st, size);
      any = any || fill[i];
    }
    if (any) {
      for (int y = 0; y < size.height; ++y) {
        const int* lab = hole_labels.ptr<int>(y);
        std::uint8_t* m = mask.ptr<std::uint8_t>(y);
        for (int x = 0; x < size.width; ++x)
          if (fill[lab[x]]) m[x] = 255;
      }
    }
  }

  // The person: the largest blob, with the pieces whose boxes reach into its box (a hand or a
  // foot that the mask split off).
  SilhouetteSummary summary;
  summary.foreground = cv::countNonZero(mask);
  int largest = -1;
  for (int i = 1; i < n; ++i)
    if (keep[i] && (largest < 0 || stats.at<int>(i, cv::CC_STAT_AREA) >
                                       stats.at<int>(largest, cv::CC_STAT_AREA)))
      largest = i;
  if (largest < 0) return summary;

  auto box = [&](int i) {
    const int* st = stats.ptr<int>(i);
    return cv::Rect(st[cv::CC_STAT_LEFT], st[cv::CC_STAT_TOP], st[cv::CC_STAT_WIDTH],
                    st[cv::CC_STAT_HEIGHT]);
  };
  cv::Rect person = box(largest);
  const int grow = std::max(2, person.height / 10);
  const cv::Rect reach(person.x - grow, person.y - grow, person.width + 2 * grow,
                       person.height + 2 * grow);
  int area = stats.at<int>(largest, cv::CC_STAT_AREA);
  int blobs = 1;
  for (int i = 1; i < n; ++i) {
    if (!keep[i] || i == largest) continue;
    const cv::Rect b = box(i);
    if ((b & reach).area() > 0) {
      person |= b;
      area += stats.at<int>(i, cv::CC_STAT_AREA);
    } else {
      ++blobs;
    }
  }
  summary.person = person;
  summary.person_area = area;
  summary.n_blobs = blobs;
  return summary;
}

}  // namespace mocap
