// WS_DCHECK: where the check tier is on (debug builds, WARPSLICE_DCHECKS) a failed check aborts
// naming its condition; where it is off the condition is not even evaluated.
#include <gtest/gtest.h>

#include "warpslice/core/dcheck.hpp"

namespace {

TEST(DCheck, AFailedCheckAbortsNamingItsConditionWhereOnAndIsNotEvaluatedWhereOff) {
  int evaluated = 0;
  WS_DCHECK((++evaluated, true));
  if (WS_DCHECK_IS_ON) {
    EXPECT_EQ(evaluated, 1);
    EXPECT_DEATH(WS_DCHECK(evaluated == 2), "WS_DCHECK failed: evaluated == 2");
  } else {
    EXPECT_EQ(evaluated, 0);
  }
}

}  // namespace
