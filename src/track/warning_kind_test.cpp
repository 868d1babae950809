// warning_kind (track.hpp): numbers out, quoted names kept.
#include <kcgmm/core/track.hpp>

#include <gtest/gtest.h>

using namespace kcgmm;

TEST(WarningKind, NumbersBecomeHashesAndQuotedNamesStay) {
  EXPECT_EQ(warning_kind("segment 'left_upper_arm' explains almost no points (7.7592e-06)"),
            "segment 'left_upper_arm' explains almost no points (#)");
  EXPECT_EQ(warning_kind("segment 'left_upper_arm' explains almost no points (0.030897)"),
            warning_kind("segment 'left_upper_arm' explains almost no points (4.2)"));
  EXPECT_NE(warning_kind("segment 'finger1' explains almost no points (1)"),
            warning_kind("segment 'finger2' explains almost no points (1)"));  // names keep their digits
  EXPECT_EQ(warning_kind("not converged after 100 iterations"), "not converged after # iterations");
  EXPECT_EQ(warning_kind("a -3.5 and +2e3, 'it''s' 12"), "a # and #, 'it''s' #");
  EXPECT_EQ(warning_kind(""), "");
  EXPECT_EQ(warning_kind("an open 'quote 1"), "an open 'quote 1");
}
