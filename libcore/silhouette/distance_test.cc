#include "silhouette/distance.h"

#include <opencv2/imgproc.hpp>

#include "check_main.h"

using namespace mocap;

namespace {

cv::Mat randomShapes(cv::Size size, int seed) {
  cv::Mat m(size, CV_8U, cv::Scalar(0));
  cv::RNG rng(seed);
  for (int i = 0; i < 6; ++i)
    cv::ellipse(m, cv::Point(rng.uniform(0, size.width), rng.uniform(0, size.height)),
                cv::Size(rng.uniform(2, 40), rng.uniform(2, 40)), rng.uniform(0, 180), 0, 360, 255,
                cv::FILLED);
  cv::rectangle(m, cv::Rect(size.width / 2, 0, 3, size.height), 255, cv::FILLED);
  return m;
}

double maxDifference(const cv::Mat& a, const cv::Mat& b, const cv::Mat& where) {
  cv::Mat diff;
  cv::absdiff(a, b, diff);
  double maxv = 0;
  cv::minMaxLoc(diff, nullptr, &maxv, nullptr, nullptr, where);
  return maxv;
}

}  // namespace

// Same weights, same propagation: our transform equals OpenCV's 3×3 one on both classes.
START_TEST(test_matches_opencv_mask3) {
  for (cv::Size size : {cv::Size(80, 60), cv::Size(320, 240), cv::Size(17, 5), cv::Size(1, 9)}) {
    for (int seed = 0; seed < 5; ++seed) {
      cv::Mat mask = randomShapes(size, seed);
      if (cv::countNonZero(mask) == 0 || cv::countNonZero(mask) == size.area()) continue;
      cv::Mat ours, outside_cv, inside_cv, inverse;
      distanceToOtherClass(mask, ours, 1e6f);
      cv::bitwise_not(mask, inverse);
      cv::distanceTransform(inverse, outside_cv, cv::DIST_L2, cv::DIST_MASK_3, CV_32F);
      cv::distanceTransform(mask, inside_cv, cv::DIST_L2, cv::DIST_MASK_3, CV_32F);
      const double out_err = maxDifference(ours, outside_cv, inverse);
      const double in_err = maxDifference(ours, inside_cv, mask);
      ck_assert_msg(out_err < 1e-3 && in_err < 1e-3, "%dx%d seed %d: outside %.4f inside %.4f",
                    size.width, size.height, seed, out_err, in_err);
    }
  }
}
END_TEST

START_TEST(test_seeds) {
  cv::Mat seeds(120, 160, CV_8U, cv::Scalar(0));
  seeds.at<uchar>(60, 80) = 255;
  seeds.at<uchar>(10, 10) = 255;
  cv::Mat ours, inverse, theirs;
  distanceToSeeds(seeds, ours, 1e6f);
  cv::bitwise_not(seeds, inverse);
  cv::distanceTransform(inverse, theirs, cv::DIST_L2, cv::DIST_MASK_3, CV_32F);
  ck_assert(maxDifference(ours, theirs, cv::Mat()) < 1e-3);
  ck_assert_float_eq(ours.at<float>(60, 80), 0.0f);
  // about 20 px from the centre seed
  ck_assert(std::fabs(ours.at<float>(60, 100) - 20 * 0.955f) < 1e-3);
}
END_TEST

START_TEST(test_one_class_only) {
  cv::Mat dist;
  distanceToOtherClass(cv::Mat(10, 10, CV_8U, cv::Scalar(0)), dist, 77.0f);
  ck_assert_float_eq(dist.at<float>(5, 5), 77.0f);
  distanceToOtherClass(cv::Mat(10, 10, CV_8U, cv::Scalar(255)), dist, 77.0f);
  ck_assert_float_eq(dist.at<float>(0, 0), 77.0f);
  distanceToSeeds(cv::Mat(10, 10, CV_8U, cv::Scalar(0)), dist, 5.0f);
  ck_assert_float_eq(dist.at<float>(9, 9), 5.0f);
}
END_TEST

START_TEST(test_writes_into_caller_memory) {
  cv::Mat mask = randomShapes(cv::Size(64, 48), 3);
  std::vector<float> memory(64 * 48);
  cv::Mat dist(48, 64, CV_32F, memory.data());
  distanceToOtherClass(mask, dist, 1e6f);
  ck_assert(dist.data == reinterpret_cast<uchar*>(memory.data()));
}
END_TEST

static Suite* distance_suite(void) {
  Suite* s = suite_create("distance");
  TCase* tc = tcase_create("chamfer");
  tcase_add_test(tc, test_matches_opencv_mask3);
  tcase_add_test(tc, test_seeds);
  tcase_add_test(tc, test_one_class_only);
  tcase_add_test(tc, test_writes_into_caller_memory);
  suite_add_tcase(s, tc);
  return s;
}

MOCAP_CHECK_MAIN(distance_suite)
