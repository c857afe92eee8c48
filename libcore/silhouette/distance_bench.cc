// Our two-sided chamfer transform against OpenCV's DIST_MASK_3 transforms on the same
// 320×240 silhouette, in the same run: distance_bench [repetitions]
#include <chrono>
#include <cstdio>
#include <cstdlib>

#include <opencv2/imgproc.hpp>

#include "silhouette/distance.h"

namespace {

template <class F>
double millisecondsPerCall(int repetitions, F&& f) {
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < repetitions; ++i) f();
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count() /
         repetitions;
}

}  // namespace

int main(int argc, char** argv) {
  const int repetitions = argc > 1 ? std::atoi(argv[1]) : 500;
  // a standing figure: torso, head, arms out, legs apart
  cv::Mat mask(240, 320, CV_8U, cv::Scalar(0));
  cv::ellipse(mask, {160, 110}, {28, 55}, 0, 0, 360, 255, cv::FILLED);
  cv::circle(mask, {160, 45}, 14, 255, cv::FILLED);
  cv::rectangle(mask, cv::Rect(70, 80, 180, 10), 255, cv::FILLED);
  cv::rectangle(mask, cv::Rect(140, 150, 14, 70), 255, cv::FILLED);
  cv::rectangle(mask, cv::Rect(168, 150, 14, 70), 255, cv::FILLED);
  cv::Mat inverse = 255 - mask, dist;
  const double ours = millisecondsPerCall(repetitions, [&] { mocap::distanceToOtherClass(mask, dist, 1e6f); });
  const double outside = millisecondsPerCall(repetitions, [&] {
    cv::distanceTransform(inverse, dist, cv::DIST_L2, cv::DIST_MASK_3, CV_32F);
  });
  const double inside = millisecondsPerCall(repetitions, [&] {
    cv::distanceTransform(mask, dist, cv::DIST_L2, cv::DIST_MASK_3, CV_32F);
  });
  std::printf("320x240 silhouette, %d repetitions, OpenCV threads %d\n", repetitions, cv::getNumThreads());
  std::printf("ours, D(S) and D(S-bar) together   %.3f ms\n", ours);
  std::printf("cv::distanceTransform, outside     %.3f ms\n", outside);
  std::printf("cv::distanceTransform, inside      %.3f ms\n", inside);
  std::printf("ours / OpenCV's two                %.2f\n", ours / (outside + inside));
  return 0;
}
