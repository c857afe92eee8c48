#include "body/body_shape.h"

#include <map>
#include <string>

#include "check_main.h"
#include "util/data_path.h"

using namespace mocap;

namespace {

TargetEntry entry(const std::string& logical, const std::string& stored = std::string()) {
  TargetEntry e;
  e.logical_path = logical;
  e.stored_path = stored.empty() ? logical : stored;
  return e;
}

std::map<std::string, double> weightsOf(const BodyShape& shape, const std::vector<TargetEntry>& catalog) {
  std::map<std::string, double> out;
  for (const WeightedTarget& t : targetWeights(shape, catalog)) out[t.stored_path] = t.weight;
  return out;
}

double at(const std::map<std::string, double>& m, const std::string& key) {
  const auto it = m.find(key);
  return it == m.end() ? 0.0 : it->second;
}

}  // namespace

START_TEST(test_age_factors_follow_makehuman) {
  // BODY-MODELS.md §3: 4 y = baby 0.67 + child 0.33; 12 y = child 0.87 + young 0.13.
  const std::vector<TargetEntry> catalog = {entry("targets/macrodetails/asian-male-baby.target"),
                                            entry("targets/macrodetails/asian-male-child.target"),
                                            entry("targets/macrodetails/asian-male-young.target"),
                                            entry("targets/macrodetails/asian-female-young.target"),
                                            entry("targets/macrodetails/caucasian-male-young.target")};
  BodyShape shape;
  shape.gender = 1.0;
  shape.age = ageSliderFromYears(4);
  ck_assert_double_eq_tol(shape.age, 0.0625, 1e-9);
  auto w = weightsOf(shape, catalog);
  ck_assert_double_eq_tol(at(w, catalog[0].stored_path), 2.0 / 3.0, 1e-9);
  ck_assert_double_eq_tol(at(w, catalog[1].stored_path), 1.0 / 3.0, 1e-9);
  ck_assert_double_eq_tol(at(w, catalog[2].stored_path), 0.0, 1e-12);

  shape.age = ageSliderFromYears(12);
  w = weightsOf(shape, catalog);
  ck_assert_double_eq_tol(at(w, catalog[1].stored_path), 0.8667, 1e-3);
  ck_assert_double_eq_tol(at(w, catalog[2].stored_path), 0.1333, 1e-3);

  // Adults are pure "young"; gender splits; other ethnicities weigh nothing.
  shape.age = ageSliderFromYears(25);
  ck_assert_double_eq_tol(shape.age, 0.5, 1e-12);
  shape.gender = 0.25;
  w = weightsOf(shape, catalog);
  ck_assert_double_eq_tol(at(w, catalog[2].stored_path), 0.25, 1e-12);
  ck_assert_double_eq_tol(at(w, catalog[3].stored_path), 0.75, 1e-12);
  ck_assert(w.count(catalog[4].stored_path) == 0);
}
END_TEST

START_TEST(test_weight_height_and_measure_sliders) {
  const std::string h = "targets/macrodetails/height/";
  // Height targets that are the same file for every weight are read once with the summed weight.
  const std::vector<TargetEntry> catalog = {
      entry("targets/macrodetails/universal-male-young-averagemuscle-minweight.target"),
      entry("targets/macrodetails/universal-male-young-averagemuscle-maxweight.target"),
      entry(h + "male-young-averagemuscle-minweight-maxheight.target", "max.target"),
      entry(h + "male-young-averagemuscle-averageweight-maxheight.target", "max.target"),
      entry(h + "male-young-averagemuscle-maxweight-maxheight.target", "max.target"),
      entry(h + "male-young-averagemuscle-averageweight-minheight.target", "min.target"),
      entry("targets/measure/measure-bust-circ-decr.target"),
      entry("targets/measure/measure-bust-circ-incr.target"),
      entry("targets/measure/measure-hips-circ-incr.target"),
      entry("targets/measure/measure-underbust-circ-incr.target")};
  BodyShape shape;
  shape.gender = 1.0;
  shape.weight = 0.8;   // max 0.6, average 0.4
  shape.height = 0.55;  // max 0.1
  shape.measure_bust = -0.3;
  shape.measure_hips = 0.2;
  const auto w = weightsOf(shape, catalog);
  ck_assert_double_eq_tol(at(w, catalog[0].stored_path), 0.0, 1e-12);
  ck_assert_double_eq_tol(at(w, catalog[1].stored_path), 0.6, 1e-12);
  ck_assert_double_eq_tol(at(w, "max.target"), 0.1, 1e-12);  // 0.1 · (0 + 0.4 + 0.6)
  ck_assert(w.count("min.target") == 0);
  ck_assert_double_eq_tol(at(w, catalog[6].stored_path), 0.3, 1e-12);
  ck_assert(w.count(catalog[7].stored_path) == 0);
  ck_assert_double_eq_tol(at(w, catalog[8].stored_path), 0.2, 1e-12);
  ck_assert(w.count(catalog[9].stored_path) == 0);  // no underbust slider
}
END_TEST

START_TEST(test_shape_check) {
  BodyShape shape;
  ck_assert(shape.Check());
  shape.age = 0.7;  // would need the `old` targets, which are not shipped
  ck_assert(!shape.Check());
  shape.age = 0.5;
  shape.measure_waist = -1.5;
  ck_assert(!shape.Check());
}
END_TEST

START_TEST(test_shipped_size_table) {
  const std::vector<BodySize> sizes = readBodySizes(dataPath("body/sizes.tsv"));
  ck_assert_int_eq(sizes.size(), 30);
  std::map<std::string, int> groups;
  for (const BodySize& s : sizes) {
    ++groups[s.group];
    ck_assert(s.shape.Check());
    ck_assert(s.height_cm >= 100 && s.height_cm <= 180);
    ck_assert(s.chest_cm > 40 && s.waist_cm > 40 && s.hip_cm > 50 && s.weight_kg > 10);
    ck_assert_double_eq_tol(s.shape.age, ageSliderFromYears(s.age_years), 1e-3);
  }
  ck_assert_int_eq(groups["men"], 10);
  ck_assert_int_eq(groups["women"], 14);
  ck_assert_int_eq(groups["children"], 6);
}
END_TEST

static Suite* body_shape_suite(void) {
  Suite* s = suite_create("body_shape");
  TCase* tc = tcase_create("sliders");
  tcase_add_test(tc, test_age_factors_follow_makehuman);
  tcase_add_test(tc, test_weight_height_and_measure_sliders);
  tcase_add_test(tc, test_shape_check);
  tcase_add_test(tc, test_shipped_size_table);
  suite_add_tcase(s, tc);
  return s;
}

MOCAP_CHECK_MAIN(body_shape_suite)
