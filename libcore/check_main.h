// A main() for a Check test program made of one suite.
#pragma once

#include <check.h>

#define MOCAP_CHECK_MAIN(make_suite)                 \
  int main(void) {                                   \
    SRunner* runner = srunner_create(make_suite());  \
    srunner_run_all(runner, CK_NORMAL);              \
    const int failed = srunner_ntests_failed(runner); \
    srunner_free(runner);                            \
    return failed == 0 ? 0 : 1;                      \
  }
