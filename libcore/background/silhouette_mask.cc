#include "silhouette_mask.h"

#include <algorithm>
#include <cstring>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "background_model.h"

namespace mocap {

namespace {

cv::Mat disk(int radius) {
  return cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * radius + 1, 2 * radius + 1));
}

void growIntoTexture(const cv::Mat& classes, int reach, cv::Mat& mask) {
  constexpr auto kTexture = static_cast<std::uint8_t>(PixelClass::kTexture);
  const int w = classes.cols, h = classes.rows;
  std::vector<int> frontier, next;
  auto open_texture = [&](int x, int y) {
    return classes.at<std::uint8_t>(y, x) == kTexture && !mask.at<std::uint8_t>(y, x);
  };
  // Step 1: texture pixels that touch the foreground (rows without any skipped at memchr's pace).
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* cls = classes.ptr<std::uint8_t>(y);
    if (!std::memchr(cls, kTexture, static_cast<size_t>(w))) continue;
    for (int x = 0; x < w; ++x) {
      if (cls[x] != kTexture || mask.at<std::uint8_t>(y, x)) continue;
      bool touches = false;
      for (int dy = -1; dy <= 1 && !touches; ++dy)
        for (int dx = -1; dx <= 1 && !touches; ++dx) {
          const int u = x + dx, v = y + dy;
          touches = u >= 0 && u < w && v >= 0 && v < h && mask.at<std::uint8_t>(v, u) == 255;
        }
      if (touches) frontier.push_back(y * w + x);
    }
  }
  for (int step = 0; step < reach && !frontier.empty(); ++step) {
    for (int i : frontier) mask.at<std::uint8_t>(i / w, i % w) = 255;
    if (step + 1 == reach) break;
    next.clear();
    for (int i : frontier) {
      const int x = i % w, y = i / w;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int u = x + dx, v = y + dy;
          if (u < 0 || u >= w || v < 0 || v >= h || !open_texture(u, v)) continue;
          mask.at<std::uint8_t>(v, u) = 254;  // queued; made 255 with its step
          next.push_back(v * w + u);
        }
    }
    std::swap(frontier, next);
  }
}

}  // namespace

bool MaskCleanupOptions::Check() const {
  return open_radius >= 0 && close_radius >= 0 && min_area >= 0 && max_hole_area >= 0 &&
         texture_reach >= 0;
}

SilhouetteSummary extractSilhouette(const cv::Mat& classes, const MaskCleanupOptions& options,
                                    cv::Mat& mask) {
  CV_Assert(classes.type() == CV_8U && options.Check());
  const cv::Size size = classes.size();
  mask.create(size, CV_8U);
  cv::compare(classes, static_cast<int>(PixelClass::kForeground), mask, cv::CMP_EQ);
  if (options.open_radius > 0) cv::morphologyEx(mask, mask, cv::MORPH_OPEN, disk(options.open_radius));
  // Texture extends the opened colour foreground, a pixel a step (8-connected), up to
  // texture_reach steps: a breadth-first walk from the foreground's edge into texture pixels,
  // which costs what the texture pixels do (not a dilation of the frame per step).
  if (options.texture_reach > 0) growIntoTexture(classes, options.texture_reach, mask);
  if (options.close_radius > 0)
    cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, disk(options.close_radius));

  // Blobs. OpenCV's statistics pass costs several times the labelling; areas and boxes are
  // one cheap pass over the labels.
  cv::Mat labels;
  const int n = cv::connectedComponents(mask, labels, 8, CV_32S);
  std::vector<int> area(static_cast<size_t>(n), 0), colour(static_cast<size_t>(n), 0);
  std::vector<cv::Rect> box(static_cast<size_t>(n));
  std::vector<int> x0(n, size.width), y0(n, size.height), x1(n, -1), y1(n, -1);
  for (int y = 0; y < size.height; ++y) {
    const int* lab = labels.ptr<int>(y);
    const std::uint8_t* cls = classes.ptr<std::uint8_t>(y);
    for (int x = 0; x < size.width; ++x) {
      const int l = lab[x];
      if (!l) continue;
      ++area[l];
      colour[l] += cls[x] == static_cast<std::uint8_t>(PixelClass::kForeground);
      x0[l] = std::min(x0[l], x);
      x1[l] = std::max(x1[l], x);
      y0[l] = std::min(y0[l], y);
      y1[l] = std::max(y1[l], y);
    }
  }
  std::vector<std::uint8_t> keep(static_cast<size_t>(n), 0);
  for (int i = 1; i < n; ++i) {
    box[i] = cv::Rect(x0[i], y0[i], x1[i] - x0[i] + 1, y1[i] - y0[i] + 1);
    // Texture alone makes no blob: it only extends colour foreground (a camouflaged head
    // joined to the neck), never starts a silhouette of its own.
    keep[i] = area[i] >= options.min_area && 2 * colour[i] >= options.min_area &&
              4 * colour[i] >= area[i];
  }
  for (int y = 0; y < size.height; ++y) {
    const int* lab = labels.ptr<int>(y);
    std::uint8_t* m = mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < size.width; ++x) m[x] = keep[lab[x]] ? 255 : 0;
  }

  // Holes: background components inside a blob's box that do not reach the box's border.
  // Looking only inside the boxes keeps this proportional to the blobs, not to the frame.
  if (options.max_hole_area > 0) {
    cv::Mat inverse, hole_labels;
    for (int i = 1; i < n; ++i) {
      if (!keep[i] || box[i].width < 3 || box[i].height < 3) continue;
      const cv::Rect roi = box[i];
      cv::bitwise_not(mask(roi), inverse);
      const int nh = cv::connectedComponents(inverse, hole_labels, 4, CV_32S);
      if (nh <= 1) continue;
      std::vector<int> hole_area(static_cast<size_t>(nh), 0);
      std::vector<std::uint8_t> reaches_border(static_cast<size_t>(nh), 0);
      for (int y = 0; y < roi.height; ++y) {
        const int* lab = hole_labels.ptr<int>(y);
        const bool edge_row = y == 0 || y == roi.height - 1;
        for (int x = 0; x < roi.width; ++x) {
          const int l = lab[x];
          if (!l) continue;
          ++hole_area[l];
          if (edge_row || x == 0 || x == roi.width - 1) reaches_border[l] = 1;
        }
      }
      std::vector<std::uint8_t> fill(static_cast<size_t>(nh), 0);
      bool any = false;
      for (int l = 1; l < nh; ++l) {
        fill[l] = !reaches_border[l] && hole_area[l] <= options.max_hole_area;
        any = any || fill[l];
      }
      if (!any) continue;
      for (int y = 0; y < roi.height; ++y) {
        const int* lab = hole_labels.ptr<int>(y);
        std::uint8_t* m = mask.ptr<std::uint8_t>(roi.y + y) + roi.x;
        for (int x = 0; x < roi.width; ++x)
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
    if (keep[i] && (largest < 0 || area[i] > area[largest])) largest = i;
  if (largest < 0) return summary;

  cv::Rect person = box[largest];
  const int grow = std::max(2, person.height / 10);
  const cv::Rect reach(person.x - grow, person.y - grow, person.width + 2 * grow,
                       person.height + 2 * grow);
  int person_area = area[largest];
  int blobs = 1;
  for (int i = 1; i < n; ++i) {
    if (!keep[i] || i == largest) continue;
    if ((box[i] & reach).area() > 0) {
      person |= box[i];
      person_area += area[i];
    } else {
      ++blobs;
    }
  }
  summary.person = person;
  summary.person_area = person_area;
  summary.n_blobs = blobs;
  return summary;
}

}  // namespace mocap
