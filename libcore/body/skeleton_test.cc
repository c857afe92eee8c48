#include "body/skeleton.h"

#include <set>
#include <string>

#include "check_main.h"

using namespace mocap;

START_TEST(test_parents_come_first) {
  ck_assert_int_eq(kJointParents[0], -1);
  for (int j = 1; j < kNumJoints; ++j) {
    ck_assert_msg(kJointParents[j] >= 0 && kJointParents[j] < j, "joint %d (%s) has parent %d", j,
                  std::string(kJointNames[j]).c_str(), kJointParents[j]);
  }
}
END_TEST

START_TEST(test_names_are_unique_and_found) {
  std::set<std::string_view> names(kJointNames.begin(), kJointNames.end());
  ck_assert_int_eq(static_cast<int>(names.size()), kNumJoints);
  for (int j = 0; j < kNumJoints; ++j) {
    auto found = jointFromName(kJointNames[j]);
    ck_assert(found.has_value());
    ck_assert_int_eq(index(*found), j);
  }
  ck_assert(!jointFromName("LHipJoint").has_value());
  ck_assert(!jointFromName("hips").has_value());
  ck_assert_int_eq(index(*jointFromName("RightForeArm")), index(Joint::RIGHT_FORE_ARM));
}
END_TEST

START_TEST(test_every_part_has_a_joint) {
  std::set<int> parts;
  for (BodyPart p : kJointParts) parts.insert(index(p));
  ck_assert_int_eq(static_cast<int>(parts.size()), kNumBodyParts);
}
END_TEST

static Suite* skeleton_suite(void) {
  Suite* s = suite_create("skeleton");
  TCase* tc = tcase_create("table");
  tcase_add_test(tc, test_parents_come_first);
  tcase_add_test(tc, test_names_are_unique_and_found);
  tcase_add_test(tc, test_every_part_has_a_joint);
  suite_add_tcase(s, tc);
  return s;
}

MOCAP_CHECK_MAIN(skeleton_suite)
