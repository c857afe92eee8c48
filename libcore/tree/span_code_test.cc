#include "tree/span_code.h"

#include <cstring>
#include <random>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "tree/bit_silhouette.h"

#include "check_main.h"  // last: Check's macros (fail) clash with the standard headers

using namespace mocap;

namespace {

using Rows = std::vector<std::vector<std::uint16_t>>;

// A random silhouette: ellipses and thick lines (limbs), so that rows split, merge, appear,
// vanish and move by any amount, touching the image's edges now and then.
cv::Mat randomMask(std::mt19937& rng, int width, int height) {
  cv::Mat m = cv::Mat::zeros(height, width, CV_8U);
  std::uniform_int_distribution<int> x(-width / 8, width + width / 8), y(-height / 8, height + height / 8);
  std::uniform_int_distribution<int> r(1, std::max(2, width / 6)), count(1, 6);
  for (int k = count(rng); k > 0; --k) {
    if (rng() % 2)
      cv::ellipse(m, {x(rng), y(rng)}, {r(rng), r(rng)}, static_cast<double>(rng() % 180), 0, 360, 255, -1);
    else
      cv::line(m, {x(rng), y(rng)}, {x(rng), y(rng)}, 255, 1 + static_cast<int>(rng() % 8));
  }
  return m;
}

struct Run {
  int y, x0, x1;
  bool operator==(const Run& o) const { return y == o.y && x0 == o.x0 && x1 == o.x1; }
};

std::vector<Run> runsOf(const cv::Mat& m, bool mirrored) {
  std::vector<Run> out;
  for (int y = 0; y < m.rows; ++y) {
    const std::uint8_t* p = m.ptr<std::uint8_t>(y);
    std::vector<Run> row;
    for (int x = 0; x < m.cols;) {
      while (x < m.cols && !p[x]) ++x;
      if (x == m.cols) break;
      const int x0 = x;
      while (x < m.cols && p[x]) ++x;
      row.push_back({y, x0, x});
    }
    if (mirrored) {
      // Flipped: x → width − x, runs in increasing x again.
      std::vector<Run> flipped;
      for (auto it = row.rbegin(); it != row.rend(); ++it) flipped.push_back({y, m.cols - it->x1, m.cols - it->x0});
      row = flipped;
    }
    out.insert(out.end(), row.begin(), row.end());
  }
  return out;
}

// Encodes through the store (as the tree builder does) and returns the code with the padding
// the tree file gives it.
std::vector<std::uint8_t> codeOf(const cv::Mat& m, int& top, int& bottom) {
  SilhouetteStore store(m.cols, m.rows);
  store.add(m);
  top = store.get(0).top;
  bottom = store.get(0).bottom;
  std::vector<std::uint8_t> code;
  spancode::encode(store.runs(0), code);
  return code;
}

template <bool kChecked, bool kMirrored>
bool decodeAll(const std::vector<std::uint8_t>& code, std::size_t bytes, int top, int bottom, int width,
               std::vector<Run>& out) {
  std::vector<std::uint8_t> padded(code.begin(), code.begin() + static_cast<std::ptrdiff_t>(bytes));
  padded.resize(bytes + spancode::kReadPastEnd, 0);
  out.clear();
  return spancode::decode<kChecked, kMirrored>(padded.data(), bytes, top, bottom, width,
                                               [&](int y, int x0, int x1) { out.push_back({y, x0, x1}); });
}

}  // namespace

START_TEST(test_round_trip_of_random_silhouettes) {
  std::mt19937 rng(7);
  for (int k = 0; k < 400; ++k) {
    const int width = (k % 3 == 0) ? 320 : (k % 3 == 1 ? 80 : 1000);
    const int height = width * 3 / 4;
    const cv::Mat m = randomMask(rng, width, height);
    int top = 0, bottom = 0;
    const std::vector<std::uint8_t> code = codeOf(m, top, bottom);
    std::vector<Run> got;
    ck_assert((decodeAll<true, false>(code, code.size(), top, bottom, width, got)));
    ck_assert(got == runsOf(m, false));
    ck_assert((decodeAll<false, false>(code, code.size(), top, bottom, width, got)));
    ck_assert(got == runsOf(m, false));
    ck_assert((decodeAll<true, true>(code, code.size(), top, bottom, width, got)));
    ck_assert(got == runsOf(m, true));
    ck_assert((decodeAll<false, true>(code, code.size(), top, bottom, width, got)));
    ck_assert(got == runsOf(m, true));
  }
}
END_TEST

START_TEST(test_edges_empty_rows_and_wide_moves) {
  // Runs touching both edges, a gap row in the middle, moves of every size.
  cv::Mat m = cv::Mat::zeros(40, 64, CV_8U);
  for (int y = 0; y < 40; ++y) {
    if (y == 17) continue;
    const int shift = (y * y) % 23;
    m(cv::Rect(0, y, 3 + shift, 1)).setTo(255);
    if (y % 5) m(cv::Rect(40 + shift % 20, y, 64 - 40 - shift % 20, 1)).setTo(255);
  }
  int top = 0, bottom = 0;
  const std::vector<std::uint8_t> code = codeOf(m, top, bottom);
  ck_assert_int_eq(top, 0);
  ck_assert_int_eq(bottom, 40);
  std::vector<Run> got;
  ck_assert((decodeAll<true, false>(code, code.size(), top, bottom, 64, got)));
  ck_assert(got == runsOf(m, false));
  ck_assert((decodeAll<true, true>(code, code.size(), top, bottom, 64, got)));
  ck_assert(got == runsOf(m, true));
  // An empty silhouette is no bytes at all.
  const std::vector<std::uint8_t> none = codeOf(cv::Mat::zeros(10, 10, CV_8U), top, bottom);
  ck_assert_int_eq(static_cast<int>(none.size()), 0);
  ck_assert((decodeAll<true, false>(none, 0, 0, 0, 10, got)));
  ck_assert(got.empty());
}
END_TEST

START_TEST(test_checked_decode_rejects_damage) {
  // Every truncation of a code, and every single-bit flip, is either rejected or decodes to
  // valid runs; neither reads outside the code and its padding (the vectors are sized exactly,
  // so a sanitizer or the allocator would catch it) nor loops.
  std::mt19937 rng(11);
  int rejected_truncations = 0, flips = 0, rejected_flips = 0;
  for (int k = 0; k < 40; ++k) {
    const int width = 160, height = 120;
    const cv::Mat m = randomMask(rng, width, height);
    int top = 0, bottom = 0;
    const std::vector<std::uint8_t> code = codeOf(m, top, bottom);
    if (code.empty()) continue;
    std::vector<Run> got;
    for (std::size_t cut = 0; cut < code.size(); ++cut)
      if (!(decodeAll<true, false>(code, cut, top, bottom, width, got))) ++rejected_truncations;
    for (std::size_t byte = 0; byte < code.size(); ++byte)
      for (int bit = 0; bit < 8; bit += 3) {
        std::vector<std::uint8_t> bad = code;
        bad[byte] = static_cast<std::uint8_t>(bad[byte] ^ (1u << bit));
        ++flips;
        if (!(decodeAll<true, false>(bad, bad.size(), top, bottom, width, got))) {
          ++rejected_flips;
          continue;
        }
        for (std::size_t i = 0; i < got.size(); ++i) {
          ck_assert(got[i].y >= top && got[i].y < bottom);
          ck_assert(got[i].x0 >= 0 && got[i].x0 < got[i].x1 && got[i].x1 <= width);
          if (i > 0 && got[i].y == got[i - 1].y) ck_assert(got[i].x0 > got[i - 1].x1);
        }
      }
  }
  // A truncated code always loses its end, which the check notices (the streams' lengths).
  ck_assert_int_gt(rejected_truncations, 0);
  ck_assert_int_gt(rejected_flips, flips / 4);
}
END_TEST

START_TEST(test_runs_match_the_store) {
  // SilhouetteStore::runs and mask agree with the image (the encoder's input).
  std::mt19937 rng(3);
  for (int k = 0; k < 50; ++k) {
    const cv::Mat m = randomMask(rng, 100 + k, 60);
    SilhouetteStore store(m.cols, m.rows);
    store.add(m);
    cv::Mat back = store.mask(0);
    ck_assert_int_eq(cv::countNonZero(back != m), 0);
    ck_assert_int_eq(static_cast<int>(store.get(0).area), cv::countNonZero(m));
    cv::Mat flipped;
    cv::flip(m, flipped, 1);
    ck_assert_int_eq(cv::countNonZero(store.mask(0, true) != flipped), 0);
  }
}
END_TEST

START_TEST(test_xor_distance_is_exact) {
  std::mt19937 rng(5);
  for (int k = 0; k < 200; ++k) {
    const int width = k % 2 ? 320 : 80, height = width * 3 / 4;
    const cv::Mat a = randomMask(rng, width, height), b = randomMask(rng, width, height);
    SilhouetteStore store(width, height);
    store.add(a);
    store.add(b);
    cv::Mat x;
    cv::bitwise_xor(a, b, x);
    const std::uint32_t exact = static_cast<std::uint32_t>(cv::countNonZero(x));
    ck_assert_uint_eq(xorDistance(store.get(0), store.get(1)), exact);
    ck_assert_uint_eq(xorDistance(store.get(1), store.get(0)), exact);
    ck_assert_uint_eq(xorDistance(store.get(0), store.get(0)), 0);
    // With a limit: exact at or below it, above it otherwise.
    const std::uint32_t limit = exact / 2;
    ck_assert_uint_gt(xorDistance(store.get(0), store.get(1), limit), limit);
    ck_assert_uint_eq(xorDistance(store.get(0), store.get(1), exact), exact);
  }
}
END_TEST

static Suite* spanCodeSuite(void) {
  Suite* s = suite_create("span_code");
  TCase* tc = tcase_create("core");
  tcase_set_timeout(tc, 60);
  tcase_add_test(tc, test_round_trip_of_random_silhouettes);
  tcase_add_test(tc, test_edges_empty_rows_and_wide_moves);
  tcase_add_test(tc, test_checked_decode_rejects_damage);
  tcase_add_test(tc, test_runs_match_the_store);
  tcase_add_test(tc, test_xor_distance_is_exact);
  suite_add_tcase(s, tc);
  return s;
}

MOCAP_CHECK_MAIN(spanCodeSuite)
