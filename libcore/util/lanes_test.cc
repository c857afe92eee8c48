#include "util/lanes.h"

#include <cmath>
#include <limits>

#include "check_main.h"

using namespace mocap;

START_TEST(test_exponential_is_within_two_ulp) {
  // every 1/4096 of [−87, 0], eight at a time, against the exact value in double
  double worst = 0.0;
  for (int i = 0; i < 87 * 4096; i += kLanes) {
    Lanes x;
    for (int l = 0; l < kLanes; ++l) x[l] = -static_cast<float>(i + l) / 4096.0f;
    const Lanes e = exponential(x);
    for (int l = 0; l < kLanes; ++l) {
      const double exact = std::exp(static_cast<double>(x[l]));
      const double ulp = std::ldexp(1.0, std::ilogb(exact) - 23);
      worst = std::max(worst, std::fabs(e[l] - exact) / ulp);
    }
  }
  ck_assert_msg(worst <= 2.0, "worst error %.2f ulp", worst);
}
END_TEST

START_TEST(test_exponential_edges) {
  const float inf = std::numeric_limits<float>::infinity();
  const Lanes x = {0.0f, -0.0f, -1.0f, -87.5f, -1000.0f, -inf, -86.9f, -0.5f};
  const Lanes e = exponential(x);
  ck_assert_float_eq(e[0], 1.0f);
  ck_assert_float_eq(e[1], 1.0f);
  ck_assert_float_eq_tol(e[2], 0.36787944f, 1e-7f);
  ck_assert_float_eq(e[3], 0.0f);
  ck_assert_float_eq(e[4], 0.0f);
  ck_assert_float_eq(e[5], 0.0f);
  ck_assert(e[6] > 0.0f && std::fabs(e[6] / std::exp(static_cast<double>(x[6])) - 1.0) < 1e-6);
  ck_assert_float_eq_tol(e[7], 0.60653066f, 1e-7f);
}
END_TEST

START_TEST(test_logarithm_is_within_two_ulp) {
  // from 2^−20 to 2^20, 1/64 of an octave apart and the lanes between, against double
  double worst = 0.0;
  for (int i = -20 * 64; i < 20 * 64; ++i) {
    Lanes x;
    for (int l = 0; l < kLanes; ++l) x[l] = std::exp2f((i + l / 8.0f) / 64.0f);
    const Lanes y = logarithm(x);
    for (int l = 0; l < kLanes; ++l) {
      const double exact = std::log(static_cast<double>(x[l]));
      const double ulp = exact == 0.0 ? std::ldexp(1.0, -149) : std::ldexp(1.0, std::ilogb(exact) - 23);
      worst = std::max(worst, std::fabs(y[l] - exact) / ulp);
    }
  }
  ck_assert_msg(worst <= 2.0, "worst error %.2f ulp", worst);
  const Lanes edges = logarithm(Lanes{1.0f, 2.0f, 0.5f, 1.41421356f, 1.41421366f, 64.0f, 1e-30f, 3e38f});
  ck_assert_float_eq(edges[0], 0.0f);
  ck_assert_float_eq_tol(edges[1], 0.69314718f, 1e-7f);
  ck_assert_float_eq_tol(edges[2], -0.69314718f, 1e-7f);
  ck_assert_float_eq_tol(edges[5], 4.15888308f, 1e-6f);
  ck_assert_float_eq_tol(edges[6], -69.0775528f, 1e-4f);
  ck_assert_float_eq_tol(edges[7], 88.596825f, 1e-4f);
  ck_assert_float_eq_tol(edges[3], edges[4], 1e-6f);  // the halving is continuous
}
END_TEST

START_TEST(test_lane_helpers) {
  const Lanes a = {-2.0f, -0.0f, 0.5f, 3.0f, -1.0f, 1.0f, 7.0f, -7.0f};
  const Lanes b = broadcast(0.75f);
  const float in[9] = {9.0f, 1.0f, 2.0f, 3.0f, 4.0f, 5.0f, 6.0f, 7.0f, 8.0f};
  const Lanes loaded = load(in + 1);  // unaligned
  const Lanes abs = absolute(a), lo = minimum(a, b), hi = maximum(a, b);
  for (int l = 0; l < kLanes; ++l) {
    ck_assert_float_eq(abs[l], std::fabs(a[l]));
    ck_assert(!std::signbit(abs[l]));
    ck_assert_float_eq(lo[l], std::min(a[l], 0.75f));
    ck_assert_float_eq(hi[l], std::max(a[l], 0.75f));
    ck_assert_float_eq(loaded[l], static_cast<float>(l + 1));
  }
  // allTrue: every lane, each lane alone false in turn
  ck_assert(allTrue(a < broadcast(8.0f)));
  ck_assert(!allTrue(a < broadcast(-8.0f)));
  for (int l = 0; l < kLanes; ++l) {
    Lanes c = broadcast(1.0f);
    c[l] = -1.0f;
    ck_assert_msg(!allTrue(c > broadcast(0.0f)), "lane %d", l);
  }
}
END_TEST

Suite* lanesSuite() {
  Suite* s = suite_create("lanes");
  TCase* tc = tcase_create("core");
  tcase_add_test(tc, test_exponential_is_within_two_ulp);
  tcase_add_test(tc, test_exponential_edges);
  tcase_add_test(tc, test_logarithm_is_within_two_ulp);
  tcase_add_test(tc, test_lane_helpers);
  suite_add_tcase(s, tc);
  return s;
}

MOCAP_CHECK_MAIN(lanesSuite)
