#include "silhouette/pyramid.h"

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "check_main.h"

using namespace mocap;

namespace {

const cv::Size kLevel(320, 240);

// A figure with a thick torso (40 px wide) and thin arms (8 px thick) held out to the sides.
constexpr int kTorsoX = 140, kTorsoW = 40, kTorsoY = 60, kTorsoH = 120;
constexpr int kArmY = 80, kArmH = 8, kArmLen = 70;

PyramidLevel figureLevel(SilhouetteDistance distance) {
  PyramidLevel level;
  level.allocate(kLevel);
  level.mask.setTo(0);
  cv::rectangle(level.mask, cv::Rect(kTorsoX, kTorsoY, kTorsoW, kTorsoH), 255, cv::FILLED);
  cv::rectangle(level.mask, cv::Rect(kTorsoX - kArmLen, kArmY, kArmLen, kArmH), 255, cv::FILLED);
  cv::rectangle(level.mask, cv::Rect(kTorsoX + kTorsoW, kArmY, kArmLen, kArmH), 255, cv::FILLED);
  PyramidOptions options;
  options.distance = distance;
  computeLevel(level, options);
  return level;
}

// The largest weight across a vertical cross-section of the arm at column x (its centreline).
float armCentreWeight(const PyramidLevel& level, int x) {
  float best = 0;
  for (int y = kArmY; y < kArmY + kArmH; ++y) best = std::max(best, level.weight.at<float>(y, x));
  return best;
}

// The largest weight across a horizontal cross-section of the torso at row y.
float torsoCentreWeight(const PyramidLevel& level, int y) {
  float best = 0;
  for (int x = kTorsoX; x < kTorsoX + kTorsoW; ++x) best = std::max(best, level.weight.at<float>(y, x));
  return best;
}

// Mean inner weight across a cross-section.
float armMeanWeight(const PyramidLevel& level, int x) {
  float sum = 0;
  for (int y = kArmY; y < kArmY + kArmH; ++y) sum += level.weight.at<float>(y, x);
  return sum / kArmH;
}

float torsoMeanWeight(const PyramidLevel& level, int y) {
  float sum = 0;
  for (int x = kTorsoX; x < kTorsoX + kTorsoW; ++x) sum += level.weight.at<float>(y, x);
  return sum / kTorsoW;
}

}  // namespace

// The paper's point (§2.2): wXOR gives the thick torso far larger inner weights than the thin
// arms; nwXOR gives every pixel on the shape skeleton the same weight.
START_TEST(test_nwxor_weighs_skeleton_equally_wxor_does_not) {
  const int arm_x = kTorsoX - kArmLen / 2;         // middle of the left arm
  const int torso_y = kTorsoY + 3 * kTorsoH / 4;   // low in the torso, away from the arms

  PyramidLevel nw = figureLevel(SilhouetteDistance::kNwXor);
  const float nw_arm = armCentreWeight(nw, arm_x), nw_torso = torsoCentreWeight(nw, torso_y);
  ck_assert_msg(std::fabs(nw_arm / nw_torso - 1.0f) < 0.05f, "nwXOR: arm %.2f torso %.2f", nw_arm,
                nw_torso);
  ck_assert_msg(std::fabs(nw_torso - 5.0f) < 0.05f, "skeleton weight %.2f is not alpha", nw_torso);
  const float nw_ratio = armMeanWeight(nw, arm_x) / torsoMeanWeight(nw, torso_y);
  ck_assert_msg(nw_ratio > 0.75f && nw_ratio < 1.35f, "nwXOR mean weight ratio %.2f", nw_ratio);

  PyramidLevel w = figureLevel(SilhouetteDistance::kWXor);
  const float w_arm = armCentreWeight(w, arm_x), w_torso = torsoCentreWeight(w, torso_y);
  ck_assert_msg(w_arm / w_torso < 0.35f, "wXOR: arm %.2f torso %.2f", w_arm, w_torso);
  ck_assert(armMeanWeight(w, arm_x) / torsoMeanWeight(w, torso_y) < 0.35f);
}
END_TEST

START_TEST(test_skeleton_runs_along_the_axes) {
  PyramidLevel level = figureLevel(SilhouetteDistance::kNwXor);
  // Along the arms: a ridge pixel within a pixel of the centreline in every column.
  for (int x = kTorsoX - kArmLen + 6; x < kTorsoX - 6; ++x) {
    bool found = false;
    for (int y = kArmY + kArmH / 2 - 1; y <= kArmY + kArmH / 2; ++y)
      found = found || level.skeleton.at<uchar>(y, x);
    ck_assert_msg(found, "no skeleton in arm column %d", x);
  }
  // Down the torso, below the arms and above the corners.
  for (int y = kArmY + 30; y < kTorsoY + kTorsoH - 25; ++y) {
    bool found = false;
    for (int x = kTorsoX + kTorsoW / 2 - 1; x <= kTorsoX + kTorsoW / 2; ++x)
      found = found || level.skeleton.at<uchar>(y, x);
    ck_assert_msg(found, "no skeleton in torso row %d", y);
  }
  // Nothing on the straight contours.
  for (int y = kArmY + 30; y < kTorsoY + kTorsoH - 25; ++y) {
    ck_assert(!level.skeleton.at<uchar>(y, kTorsoX));
    ck_assert(!level.skeleton.at<uchar>(y, kTorsoX + kTorsoW - 1));
  }
  ck_assert_int_eq(cv::countNonZero(level.skeleton & ~level.mask), 0);
}
END_TEST

START_TEST(test_distance_transforms) {
  PyramidLevel level;
  level.allocate(kLevel);
  level.mask.setTo(0);
  cv::circle(level.mask, cv::Point(160, 120), 50, 255, cv::FILLED);
  computeLevel(level, PyramidOptions{});
  // chamfer distances are within 5% of the Euclidean ones
  const float centre = level.dist_inside.at<float>(120, 160);
  ck_assert_msg(std::fabs(centre / 50.5f - 1.0f) < 0.05f, "D(inverse S) at the centre %.2f", centre);
  ck_assert_float_eq(level.dist_outside.at<float>(120, 160), 0.0f);
  ck_assert_float_eq(level.dist_inside.at<float>(5, 5), 0.0f);
  const float out = level.dist_outside.at<float>(120, 160 + 50 + 20);
  ck_assert_msg(std::fabs(out / 20.0f - 1.0f) < 0.05f, "D(S) 20 px out: %.2f", out);
  // The disk's skeleton is its centre.
  ck_assert(level.skeleton.at<uchar>(120, 160));
  ck_assert(!level.skeleton.at<uchar>(120, 160 + 25));
  // nwXOR: D(S) outside, α at the skeleton, α·d/(d + D(S_sk)) between.
  ck_assert_float_eq_tol(level.weight.at<float>(120, 160 + 70), out, 1e-4);
  ck_assert_float_eq_tol(level.weight.at<float>(120, 160), 5.0f, 1e-4);
  const float half = level.weight.at<float>(120, 160 + 25);
  ck_assert_msg(half > 2.0f && half < 3.0f, "halfway weight %.2f", half);
}
END_TEST

START_TEST(test_xor_weights_are_one) {
  PyramidLevel level = figureLevel(SilhouetteDistance::kXor);
  double minv, maxv;
  cv::minMaxLoc(level.weight, &minv, &maxv);
  ck_assert(minv == 1.0 && maxv == 1.0);
  ck_assert_double_eq_tol(level.inside_weight_sum, cv::countNonZero(level.mask), 1e-6);
}
END_TEST

START_TEST(test_empty_and_full_masks_stay_finite) {
  for (int fill : {0, 255}) {
    PyramidLevel level;
    level.allocate(cv::Size(80, 60));
    level.mask.setTo(fill);
    computeLevel(level, PyramidOptions{});
    ck_assert(cv::checkRange(level.weight));
    ck_assert(cv::checkRange(level.dist_outside));
    ck_assert(cv::checkRange(level.dist_skeleton));
  }
}
END_TEST

START_TEST(test_window_keeps_aspect_and_contains_person) {
  const cv::Rect person(100, 50, 40, 140);
  const cv::Rect w = pyramidWindow(person, cv::Size(80, 60), 0.15f);
  ck_assert_int_eq((w & person).area(), person.area());
  ck_assert_msg(std::abs(w.width * 60 - w.height * 80) <= 80, "window %dx%d", w.width, w.height);
  ck_assert(w.height >= 140 + 2 * 21 - 1);
  ck_assert(std::abs((w.x + w.width / 2) - 120) <= 1);
  ck_assert_int_eq(pyramidWindow(cv::Rect(), cv::Size(80, 60), 0.15f).area(), 0);
}
END_TEST

START_TEST(test_resample_pads_outside_the_mask) {
  cv::Mat mask(240, 320, CV_8U, cv::Scalar(255));
  cv::Mat level(60, 80, CV_8U);
  // Half of this window lies left of the image.
  resampleWindow(mask, cv::Rect(-160, 0, 320, 240), level);
  ck_assert_int_eq(cv::countNonZero(level(cv::Rect(0, 0, 39, 60))), 0);
  ck_assert_int_eq(cv::countNonZero(level(cv::Rect(41, 0, 39, 60))), 39 * 60);
  // Enlarging: a 40×30 window to 80×60.
  cv::Mat small(240, 320, CV_8U, cv::Scalar(0));
  cv::rectangle(small, cv::Rect(10, 10, 20, 10), 255, cv::FILLED);
  resampleWindow(small, cv::Rect(0, 0, 40, 30), level);
  const int area = cv::countNonZero(level);
  ck_assert_msg(std::abs(area - 800) < 80, "enlarged area %d", area);
}
END_TEST

START_TEST(test_options_check) {
  PyramidOptions options;
  ck_assert(options.Check());
  options.levels = {{80, 60}, {160, 90}};
  ck_assert(!options.Check());
  options.levels = {};
  ck_assert(!options.Check());
  options.levels = {{64, 48}, {128, 96}, {256, 192}, {512, 384}};
  ck_assert(options.Check());
}
END_TEST

static Suite* pyramid_suite(void) {
  Suite* s = suite_create("pyramid");
  TCase* tc = tcase_create("weights");
  tcase_add_test(tc, test_nwxor_weighs_skeleton_equally_wxor_does_not);
  tcase_add_test(tc, test_skeleton_runs_along_the_axes);
  tcase_add_test(tc, test_distance_transforms);
  tcase_add_test(tc, test_xor_weights_are_one);
  tcase_add_test(tc, test_empty_and_full_masks_stay_finite);
  suite_add_tcase(s, tc);
  TCase* tw = tcase_create("window");
  tcase_add_test(tw, test_window_keeps_aspect_and_contains_person);
  tcase_add_test(tw, test_resample_pads_outside_the_mask);
  tcase_add_test(tw, test_options_check);
  suite_add_tcase(s, tw);
  return s;
}

MOCAP_CHECK_MAIN(pyramid_suite)
