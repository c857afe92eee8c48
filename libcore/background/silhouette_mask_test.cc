#include "background/silhouette_mask.h"

#include <opencv2/imgproc.hpp>

#include "background/background_model.h"
#include "check_main.h"

using namespace mocap;

namespace {

const cv::Size kSize(160, 120);
constexpr auto kFg = static_cast<int>(PixelClass::kForeground);

cv::Mat emptyClasses() { return cv::Mat(kSize, CV_8U, cv::Scalar(static_cast<int>(PixelClass::kBackground))); }

}  // namespace

START_TEST(test_specks_and_small_blobs_are_dropped) {
  cv::Mat classes = emptyClasses();
  cv::Mat(kSize, CV_8U, cv::Scalar(0)).copyTo(classes);
  cv::RNG rng(1);
  for (int i = 0; i < 60; ++i) classes.at<uchar>(rng.uniform(0, kSize.height), rng.uniform(0, kSize.width)) = kFg;
  cv::rectangle(classes, cv::Rect(10, 10, 6, 6), kFg, cv::FILLED);    // 36 px < min_area
  cv::rectangle(classes, cv::Rect(60, 20, 20, 60), kFg, cv::FILLED);  // the person
  cv::Mat mask;
  MaskCleanupOptions options;
  SilhouetteSummary s = extractSilhouette(classes, options, mask);
  ck_assert_int_eq(s.n_blobs, 1);
  ck_assert_int_eq(s.person.x, 60);
  ck_assert_int_eq(s.person.y, 20);
  ck_assert_int_eq(s.person.width, 20);
  ck_assert_int_eq(s.person.height, 60);
  ck_assert_int_eq(cv::countNonZero(mask(cv::Rect(0, 0, 40, 40))), 0);
  ck_assert_int_eq(s.foreground, cv::countNonZero(mask));
  ck_assert(s.foreground >= 1150 && s.foreground <= 1250);
}
END_TEST

START_TEST(test_small_holes_filled_large_ones_kept) {
  cv::Mat classes = emptyClasses();
  cv::rectangle(classes, cv::Rect(40, 20, 60, 80), kFg, cv::FILLED);
  cv::rectangle(classes, cv::Rect(50, 30, 5, 5), static_cast<int>(PixelClass::kShadow), cv::FILLED);  // 25 px: clothing like the floor
  const cv::Rect gap(70, 50, 20, 30);  // 600 px: background seen between arm and body
  cv::rectangle(classes, gap, 0, cv::FILLED);
  cv::Mat mask;
  extractSilhouette(classes, MaskCleanupOptions{}, mask);
  ck_assert_int_eq(cv::countNonZero(mask(cv::Rect(50, 30, 5, 5))), 25);
  ck_assert_int_lt(cv::countNonZero(mask(gap)), 40);
}
END_TEST

START_TEST(test_person_pieces_merge_other_people_count) {
  cv::Mat classes = emptyClasses();
  cv::rectangle(classes, cv::Rect(40, 20, 20, 70), kFg, cv::FILLED);  // body
  cv::rectangle(classes, cv::Rect(62, 40, 12, 10), kFg, cv::FILLED);  // a hand split off
  cv::rectangle(classes, cv::Rect(120, 30, 15, 50), kFg, cv::FILLED); // somebody else
  cv::Mat mask;
  SilhouetteSummary s = extractSilhouette(classes, MaskCleanupOptions{}, mask);
  ck_assert_int_eq(s.n_blobs, 2);
  ck_assert_int_eq(s.person.x, 40);
  ck_assert_int_eq(s.person.x + s.person.width, 74);
}
END_TEST

// Texture (a camouflaged head) extends colour foreground it touches; alone, or as most of a blob
// with a speck of colour in it, it makes no silhouette.
START_TEST(test_texture_only_extends_colour) {
  constexpr auto kTex = static_cast<int>(PixelClass::kTexture);
  cv::Mat classes = emptyClasses();
  cv::rectangle(classes, cv::Rect(60, 40, 20, 60), kFg, cv::FILLED);   // the body
  cv::rectangle(classes, cv::Rect(64, 30, 12, 10), kTex, cv::FILLED);  // its head
  cv::rectangle(classes, cv::Rect(10, 10, 20, 20), kTex, cv::FILLED);  // texture alone
  cv::rectangle(classes, cv::Rect(110, 60, 30, 30), kTex, cv::FILLED); // texture with a speck
  cv::rectangle(classes, cv::Rect(120, 70, 5, 5), kFg, cv::FILLED);
  cv::Mat mask;
  const SilhouetteSummary s = extractSilhouette(classes, MaskCleanupOptions(), mask);
  ck_assert_int_ge(cv::countNonZero(mask(cv::Rect(64, 30, 12, 10))), 12 * 10 - 4);  // opened corners
  ck_assert_int_eq(s.person.y, 30);
  ck_assert_int_eq(s.n_blobs, 1);
  ck_assert_int_eq(cv::countNonZero(mask(cv::Rect(0, 0, 40, 40))), 0);
  ck_assert_int_eq(cv::countNonZero(mask(cv::Rect(105, 55, 40, 40))), 0);
}
END_TEST

START_TEST(test_nothing_seen) {
  cv::Mat mask;
  SilhouetteSummary s = extractSilhouette(emptyClasses(), MaskCleanupOptions{}, mask);
  ck_assert_int_eq(s.n_blobs, 0);
  ck_assert_int_eq(s.person.area(), 0);
  ck_assert_int_eq(cv::countNonZero(mask), 0);
}
END_TEST

START_TEST(test_writes_into_caller_memory) {
  cv::Mat classes = emptyClasses();
  cv::rectangle(classes, cv::Rect(40, 20, 20, 70), kFg, cv::FILLED);
  std::vector<uchar> memory(kSize.area());
  cv::Mat mask(kSize, CV_8U, memory.data());
  extractSilhouette(classes, MaskCleanupOptions{}, mask);
  ck_assert(mask.data == memory.data());
  ck_assert_int_eq(memory[50 * kSize.width + 50], 255);
}
END_TEST

static Suite* mask_suite(void) {
  Suite* s = suite_create("silhouette_mask");
  TCase* tc = tcase_create("cleanup");
  tcase_add_test(tc, test_specks_and_small_blobs_are_dropped);
  tcase_add_test(tc, test_small_holes_filled_large_ones_kept);
  tcase_add_test(tc, test_person_pieces_merge_other_people_count);
  tcase_add_test(tc, test_texture_only_extends_colour);
  tcase_add_test(tc, test_nothing_seen);
  tcase_add_test(tc, test_writes_into_caller_memory);
  suite_add_tcase(s, tc);
  return s;
}

MOCAP_CHECK_MAIN(mask_suite)
