#include "overlay/projection_fit.h"

#include <cmath>
#include <random>
#include <vector>

#include <opencv2/core.hpp>

#include "check_main.h"

using namespace mocap;

namespace {

// 27 points where a person stands, 3.5 m in front of the camera.
std::vector<glm::vec3> bodyPoints(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> x(-800.0f, 800.0f), y(-1000.0f, 900.0f),
      z(3200.0f, 3800.0f);
  std::vector<glm::vec3> points;
  for (int i = 0; i < 27; ++i) points.emplace_back(x(rng), y(rng), z(rng));
  return points;
}

std::vector<glm::vec2> project(const PinholeIntrinsics& k, const std::vector<glm::vec3>& points) {
  std::vector<glm::vec2> pixels;
  for (const glm::vec3& p : points)
    pixels.emplace_back(k.fx * p.x / p.z + k.cx, k.fy * p.y / p.z + k.cy);
  return pixels;
}

void assertSame(const PinholeIntrinsics& fitted, const PinholeIntrinsics& truth, float tol) {
  ck_assert_int_eq(fitted.width, truth.width);
  ck_assert_int_eq(fitted.height, truth.height);
  ck_assert_float_eq_tol(fitted.fx, truth.fx, tol);
  ck_assert_float_eq_tol(fitted.fy, truth.fy, tol);
  ck_assert_float_eq_tol(fitted.cx, truth.cx, tol);
  ck_assert_float_eq_tol(fitted.cy, truth.cy, tol);
}

}  // namespace

START_TEST(test_recovers_the_projection) {
  for (const Camera& camera : {Camera::standard(320, 240), Camera::standard(640, 480)}) {
    PinholeIntrinsics k = camera.intrinsics;
    k.cx += 7.25f;  // an off-centre principal point is found too
    const std::vector<glm::vec3> points = bodyPoints(1);
    const auto fit = fitProjection(points, project(k, points), k.width, k.height);
    ck_assert(fit.has_value());
    assertSame(fit->intrinsics, k, 1e-2f);
    ck_assert_int_eq(fit->points, 27);
    ck_assert(fit->rms_px < 1e-3 && fit->max_px < 1e-3);
    ck_assert(!fit->square_pixels_assumed);
  }
}
END_TEST

// videoscale maps pixel centres, u' = (u + ½)·s − ½: the fit finds Camera::scaled's intrinsics,
// whatever the two scales.
START_TEST(test_follows_a_rescale) {
  const PinholeIntrinsics k = Camera::standard(640, 480).intrinsics;
  const std::vector<glm::vec3> points = bodyPoints(2);
  for (const cv::Size& size : {cv::Size(320, 240), cv::Size(161, 121), cv::Size(800, 300)}) {
    const float sx = size.width / 640.0f, sy = size.height / 480.0f;
    std::vector<glm::vec2> pixels = project(k, points);
    for (glm::vec2& p : pixels) p = glm::vec2((p.x + 0.5f) * sx - 0.5f, (p.y + 0.5f) * sy - 0.5f);
    const auto fit = fitProjection(points, pixels, size.width, size.height);
    ck_assert(fit.has_value());
    assertSame(fit->intrinsics, k.scaled(size.width, size.height), 1e-2f);
    ck_assert(fit->max_px < 1e-3);
  }
}
END_TEST

START_TEST(test_points_behind_the_camera_are_left_out) {
  const PinholeIntrinsics k = Camera::standard(320, 240).intrinsics;
  std::vector<glm::vec3> points = bodyPoints(3);
  std::vector<glm::vec2> pixels = project(k, points);
  points.emplace_back(100.0f, 100.0f, -500.0f);
  pixels.emplace_back(-1.0f, -1.0f);  // what mocapsrc writes for a joint behind the camera
  points.emplace_back(100.0f, 100.0f, 0.0f);
  pixels.emplace_back(-1.0f, -1.0f);
  const auto fit = fitProjection(points, pixels, k.width, k.height);
  ck_assert(fit.has_value());
  ck_assert_int_eq(fit->points, 27);
  assertSame(fit->intrinsics, k, 1e-2f);
}
END_TEST

// Points on a vertical line through the optical centre say nothing about fx: it is taken
// equal to fy.
START_TEST(test_degenerate_axis_borrows_the_other_focal_length) {
  const PinholeIntrinsics k = Camera::standard(320, 240).intrinsics;
  std::vector<glm::vec3> points;
  for (int i = 0; i < 10; ++i) points.emplace_back(0.0f, -900.0f + 200.0f * i, 3500.0f);
  const auto fit = fitProjection(points, project(k, points), k.width, k.height);
  ck_assert(fit.has_value());
  ck_assert(fit->square_pixels_assumed);
  assertSame(fit->intrinsics, k, 1e-2f);
}
END_TEST

START_TEST(test_no_fit_without_enough_information) {
  const PinholeIntrinsics k = Camera::standard(320, 240).intrinsics;
  // two points
  std::vector<glm::vec3> two = {{0, 0, 3000}, {100, 200, 3000}};
  ck_assert(!fitProjection(two, project(k, two), 320, 240).has_value());
  // all at one place
  std::vector<glm::vec3> same(27, glm::vec3(10.0f, 20.0f, 3000.0f));
  ck_assert(!fitProjection(same, project(k, same), 320, 240).has_value());
  // all zero (a pose meta that holds no pose)
  std::vector<glm::vec3> zero(27, glm::vec3(0.0f));
  ck_assert(!fitProjection(zero, std::vector<glm::vec2>(27, glm::vec2(0.0f)), 320, 240)
                 .has_value());
  // mirrored pixels are no pinhole projection
  std::vector<glm::vec3> points = bodyPoints(4);
  std::vector<glm::vec2> pixels = project(k, points);
  for (glm::vec2& p : pixels) p.x = 319.0f - p.x;
  ck_assert(!fitProjection(points, pixels, 320, 240).has_value());
  // not finite
  pixels = project(k, points);
  points[0].x = NAN;
  const auto fit = fitProjection(points, pixels, 320, 240);
  ck_assert(fit.has_value() && fit->points == 26);
}
END_TEST

// 2D joints with noise (a tracker that rounds to its working pixels): still close.
START_TEST(test_noise_gives_a_close_fit) {
  const PinholeIntrinsics k = Camera::standard(320, 240).intrinsics;
  const std::vector<glm::vec3> points = bodyPoints(5);
  std::vector<glm::vec2> pixels = project(k, points);
  std::mt19937 rng(6);
  std::uniform_real_distribution<float> noise(-0.5f, 0.5f);
  for (glm::vec2& p : pixels) p += glm::vec2(noise(rng), noise(rng));
  const auto fit = fitProjection(points, pixels, 320, 240);
  ck_assert(fit.has_value());
  ck_assert_float_eq_tol(fit->intrinsics.fx, k.fx, 0.02f * k.fx);
  ck_assert_float_eq_tol(fit->intrinsics.fy, k.fy, 0.02f * k.fy);
  ck_assert(fit->rms_px < 0.6 && fit->max_px < 1.0);
}
END_TEST

Suite* projectionFitSuite() {
  Suite* s = suite_create("projection_fit");
  TCase* tc = tcase_create("fit");
  tcase_add_test(tc, test_recovers_the_projection);
  tcase_add_test(tc, test_follows_a_rescale);
  tcase_add_test(tc, test_points_behind_the_camera_are_left_out);
  tcase_add_test(tc, test_degenerate_axis_borrows_the_other_focal_length);
  tcase_add_test(tc, test_no_fit_without_enough_information);
  tcase_add_test(tc, test_noise_gives_a_close_fit);
  suite_add_tcase(s, tc);
  return s;
}

MOCAP_CHECK_MAIN(projectionFitSuite)
