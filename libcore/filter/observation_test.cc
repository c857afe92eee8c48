#include "filter/observation.h"

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "check_main.h"

using namespace mocap;

namespace {

cv::Mat randomBlobs(cv::Size size, int seed, int count) {
  cv::Mat m(size, CV_8U, cv::Scalar(0));
  cv::RNG rng(seed);
  for (int i = 0; i < count; ++i)
    cv::ellipse(m, cv::Point(rng.uniform(0, size.width), rng.uniform(0, size.height)),
                cv::Size(rng.uniform(1, size.width / 4), rng.uniform(1, size.height / 4)),
                rng.uniform(0, 180), 0, 360, 255, cv::FILLED);
  return m;
}

// Calls f(row, x0, x1) for the runs of `mask`.
auto spansOf(const cv::Mat& mask) {
  return [&mask](auto&& f) {
    for (int y = 0; y < mask.rows; ++y) {
      const uchar* r = mask.ptr<uchar>(y);
      for (int x = 0; x < mask.cols;) {
        if (!r[x]) { ++x; continue; }
        int e = x;
        while (e < mask.cols && r[e]) ++e;
        f(y, x, e);
        x = e;
      }
    }
  };
}

// Whether the frame (`working`) shows level pixel (u, v) of a level of `size` over `window`: its
// centre, in working pixels, inside the frame. An empty `working`: the whole level is in it.
bool inFrame(int u, int v, cv::Size size, const cv::Rect2d& window, cv::Size working) {
  if (working.empty()) return true;
  const double x = window.x + (u + 0.5) * window.width / size.width - 0.5;
  const double y = window.y + (v + 0.5) * window.height / size.height - 0.5;
  return x >= -0.5 && x < working.width - 0.5 && y >= -0.5 && y < working.height - 0.5;
}

// The dense weighted XOR of `model` (at tree resolution, mapped by `map`) against the level:
// only where the frame shows the level, and beyond the level only beyond its edges in the frame.
double denseDistance(const cv::Mat& obs_mask, const cv::Mat& weight, const cv::Mat& model, const LevelMap& map,
                     float outside_weight, const cv::Rect2d& window = {}, cv::Size working = {}) {
  double sum = 0;
  // observed pixels: model value by the inverse map (pixel centre rule)
  for (int v = 0; v < obs_mask.rows; ++v)
    for (int u = 0; u < obs_mask.cols; ++u) {
      if (!inFrame(u, v, obs_mask.size(), window, working)) continue;
      const int tu = static_cast<int>(std::floor((u - map.bx) / map.ax + 0.5));
      const int tv = static_cast<int>(std::floor((v - map.by) / map.ay + 0.5));
      const bool m = tu >= 0 && tv >= 0 && tu < model.cols && tv < model.rows && model.at<uchar>(tv, tu);
      const bool o = obs_mask.at<uchar>(v, u);
      if (m != o) sum += weight.at<float>(v, u);
    }
  // model pixels mapped beyond the level: charged unless beyond an edge that is out of the frame
  const bool framed = !working.empty();
  const bool top_in = !framed || window.y > 0, bottom_in = !framed || window.y + window.height < working.height;
  const bool left_in = !framed || window.x > 0, right_in = !framed || window.x + window.width < working.width;
  for (int tv = 0; tv < model.rows; ++tv)
    for (int tu = 0; tu < model.cols; ++tu) {
      if (!model.at<uchar>(tv, tu)) continue;
      const int v0 = static_cast<int>(std::ceil(map.ay * (tv - 0.5) + map.by));
      const int v1 = static_cast<int>(std::ceil(map.ay * (tv + 0.5) + map.by));
      const int u0 = static_cast<int>(std::ceil(map.ax * (tu - 0.5) + map.bx));
      const int u1 = static_cast<int>(std::ceil(map.ax * (tu + 0.5) + map.bx));
      for (int v = v0; v < v1; ++v)
        for (int u = u0; u < u1; ++u) {
          if (!(v < 0 || u < 0 || v >= obs_mask.rows || u >= obs_mask.cols)) continue;
          if ((v < 0 && !top_in) || (v >= obs_mask.rows && !bottom_in) || (u < 0 && !left_in) ||
              (u >= obs_mask.cols && !right_in))
            continue;
          sum += outside_weight;
        }
    }
  return sum / (obs_mask.cols * obs_mask.rows);
}

}  // namespace

START_TEST(test_span_sums_equal_dense_weighted_xor) {
  const cv::Size level(160, 120);
  for (int seed = 0; seed < 6; ++seed) {
    const cv::Mat obs = randomBlobs(level, seed, 4);
    cv::Mat weight(level, CV_32F);
    cv::RNG(seed + 100).fill(weight, cv::RNG::UNIFORM, 0.0, 10.0);
    const ObservedLevel observed(obs, weight);
    const cv::Mat model = randomBlobs(cv::Size(80, 60), seed + 50, 3);
    for (const LevelMap map : {LevelMap{1, 1, 0, 0}, LevelMap{2, 2, 0.5, 0.5}, LevelMap{1.7, 1.7, -9.3, 12.4},
                               LevelMap{2.2, 2.2, 40, -30}}) {
      const double spans = mappedDistance(observed, map, spansOf(model));
      const double dense = denseDistance(obs, weight, model, map, observed.outsideWeight());
      ck_assert_msg(std::fabs(spans - dense) < 1e-6 * std::max(1.0, dense),
                    "seed %d a %.2f: spans %.6f dense %.6f", seed, map.ax, spans, dense);
    }
  }
}
END_TEST

// A window reaching beyond the frame (a person near its edge, or cut by it): what the frame does
// not show costs nothing, seen through the window or beyond the level's edges.
START_TEST(test_span_sums_beyond_the_frame_equal_dense) {
  const cv::Size level(80, 60), working(320, 240);
  const cv::Rect2d windows[] = {{200, 150, 160, 120},   // beyond the bottom and right
                                {-37, -21, 160, 120},   // beyond the top and left
                                {-20, 100, 360, 270},   // beyond three sides
                                {60, 40, 160, 120}};    // inside: as without a frame
  for (int seed = 0; seed < 4; ++seed) {
    const cv::Mat obs = randomBlobs(level, seed, 4);
    cv::Mat weight(level, CV_32F);
    cv::RNG(seed + 200).fill(weight, cv::RNG::UNIFORM, 0.0, 10.0);
    const cv::Mat model = randomBlobs(cv::Size(80, 60), seed + 70, 3);
    for (const cv::Rect2d& window : windows) {
      const ObservedLevel observed(obs, weight, window, working);
      for (const LevelMap map : {LevelMap{1, 1, 0, 0}, LevelMap{1.7, 1.7, -9.3, 12.4}, LevelMap{2.2, 2.2, 40, -30},
                                 LevelMap{1.3, 1.3, -30, 25}}) {
        const double spans = mappedDistance(observed, map, spansOf(model));
        const double dense = denseDistance(obs, weight, model, map, observed.outsideWeight(), window, working);
        ck_assert_msg(std::fabs(spans - dense) < 1e-6 * std::max(1.0, dense), "seed %d window (%.0f, %.0f): spans %.6f dense %.6f",
                      seed, window.x, window.y, spans, dense);
      }
    }
    // the window inside the frame: the same as a level with no frame
    const ObservedLevel inside(obs, weight, windows[3], working), unframed(obs, weight);
    ck_assert_double_eq(mappedDistance(inside, LevelMap{1.3, 1.3, -30, 25}, spansOf(model)),
                        mappedDistance(unframed, LevelMap{1.3, 1.3, -30, 25}, spansOf(model)));
  }
  // A model that runs on below the frame costs what it costs cut at the frame's edge.
  cv::Mat person(level, CV_8U, cv::Scalar(0));
  cv::rectangle(person, cv::Rect(30, 10, 20, 50), 255, cv::FILLED);  // the level's bottom rows
  const cv::Mat flat(level, CV_32F, cv::Scalar(1.0f));
  const cv::Rect2d low(100, 160, 160, 120);  // rows 40 .. 59 of the level are below the frame
  const ObservedLevel observed(person, flat, low, working);
  cv::Mat longer(level, CV_8U, cv::Scalar(0)), cut(level, CV_8U, cv::Scalar(0));
  cv::rectangle(longer, cv::Rect(30, 10, 20, 50), 255, cv::FILLED);
  cv::rectangle(cut, cv::Rect(30, 10, 20, 30), 255, cv::FILLED);  // to row 39, where the frame ends
  ck_assert(mappedDistance(observed, LevelMap{}, spansOf(longer)) < 1e-12);
  ck_assert(mappedDistance(observed, LevelMap{}, spansOf(cut)) < 1e-12);
  cv::Mat shorter(level, CV_8U, cv::Scalar(0));
  cv::rectangle(shorter, cv::Rect(30, 10, 20, 25), 255, cv::FILLED);  // to row 34: 5 rows missed
  ck_assert(std::fabs(mappedDistance(observed, LevelMap{}, spansOf(shorter)) * level.area() - 5 * 20) < 1e-9);
  ck_assert_int_eq(observed.chargedBelow(), 0);
  ck_assert_int_eq(observed.chargedAbove(), 1);
}
END_TEST

START_TEST(test_identical_silhouettes_cost_nothing) {
  const cv::Mat obs = randomBlobs(cv::Size(80, 60), 3, 3);
  const cv::Mat weight(obs.size(), CV_32F, cv::Scalar(2.0f));
  const ObservedLevel observed(obs, weight);
  ck_assert(std::fabs(mappedDistance(observed, LevelMap{}, spansOf(obs))) < 1e-9);
  // a model that covers nothing costs Σ w over the silhouette
  const cv::Mat none(obs.size(), CV_8U, cv::Scalar(0));
  ck_assert(std::fabs(mappedDistance(observed, LevelMap{}, spansOf(none)) * obs.total() -
                      observed.insideSum()) < 1e-6);
  ck_assert_int_eq(observed.area(), cv::countNonZero(obs));
}
END_TEST

START_TEST(test_level_map_inverts_the_window) {
  // The tree's 80×60 level of the 320×240 frame; the observed window (100, 50, 160, 120) at 80×60.
  Observation obs;
  obs.window = cv::Rect2d(100, 50, 160, 120);
  obs.working = cv::Size(320, 240);
  obs.levels.emplace_back(cv::Mat(60, 80, CV_8U, cv::Scalar(0)), cv::Mat(60, 80, CV_32F, cv::Scalar(1)));
  Placement identity;
  const LevelMap m = LevelMap::make(identity, cv::Size(80, 60), cv::Size(320, 240), obs, 0);
  // tree pixel (30, 20) is canonical working (121.5, 81.5) → the same working pixel → window
  // level ((121.5 − 100 + 0.5)·0.5 − 0.5, (81.5 − 50 + 0.5)·0.5 − 0.5) = (10.5, 15.5)
  ck_assert(std::fabs(m.ax * 30 + m.bx - 10.5) < 1e-9);
  ck_assert(std::fabs(m.ay * 20 + m.by - 15.5) < 1e-9);
  ck_assert(std::fabs(m.ax - 2.0) < 1e-9);
}
END_TEST

static Suite* observation_suite(void) {
  Suite* s = suite_create("observation");
  TCase* tc = tcase_create("spans");
  tcase_add_test(tc, test_span_sums_equal_dense_weighted_xor);
  tcase_add_test(tc, test_span_sums_beyond_the_frame_equal_dense);
  tcase_add_test(tc, test_identical_silhouettes_cost_nothing);
  tcase_add_test(tc, test_level_map_inverts_the_window);
  suite_add_tcase(s, tc);
  return s;
}

MOCAP_CHECK_MAIN(observation_suite)
