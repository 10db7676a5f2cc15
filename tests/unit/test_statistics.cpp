// The distributions behind `rig plan` and the campaign readings, against
// values from scipy.stats 1.10 (t.ppf, chi2.ppf, t.cdf), and the
// realizations-needed count against the same formula iterated in scipy.
#include <gtest/gtest.h>

#include "common/statistics.hpp"

namespace {

TEST(Statistics, StudentQuantilesMatchScipy) {
  struct Q { double p, dof, t; };
  for (const Q q : {Q{0.975, 1, 12.706204736432095}, Q{0.975, 2, 4.302652729911275}, Q{0.975, 4, 2.7764451051977987},
                    Q{0.8, 4, 0.94096457719753}, Q{0.975, 10, 2.2281388519649385}, Q{0.995, 3, 5.84090929975643},
                    Q{0.8, 1, 1.3763819204924512}}) {
    EXPECT_NEAR(common::student_t_quantile(q.p, q.dof), q.t, 1e-8 * q.t) << q.p << " " << q.dof;
    EXPECT_NEAR(common::student_t_quantile(1 - q.p, q.dof), -q.t, 1e-8 * q.t);
  }
  EXPECT_NEAR(common::student_t_cdf(-2.5, 3), 0.04385332350403277, 1e-12);
  // Many degrees of freedom: the normal.
  EXPECT_NEAR(common::student_t_quantile(0.975, 1e6), common::normal_quantile(0.975), 1e-5);
}

TEST(Statistics, ChiSquareQuantilesMatchScipy) {
  struct Q { double p, dof, x; };
  for (const Q q : {Q{0.1, 4, 1.063623216779224}, Q{0.05, 2, 0.10258658877510106}, Q{0.9, 10, 15.987179172105265},
                    Q{0.025, 1, 0.0009820691171752555}})
    EXPECT_NEAR(common::chi_square_quantile(q.p, q.dof), q.x, 1e-8 * q.x) << q.p << " " << q.dof;
}

TEST(Statistics, RealizationsNeededMatchTheIteratedFormula) {
  EXPECT_EQ(common::realizations_needed(0.01, 0.02, 0.95, 0.8, true), 6);
  EXPECT_EQ(common::realizations_needed(0.01, 0.02, 0.95, 0.8, false), 5);
  EXPECT_EQ(common::realizations_needed(0.03, 0.01, 0.95, 0.8, true), 143);
  EXPECT_EQ(common::realizations_needed(0.03, 0.01, 0.99, 0.9, false), 137);
  EXPECT_EQ(common::realizations_needed(0.0, 0.01, 0.95, 0.8, true), 2);  // no scatter: the least a t test takes
  EXPECT_EQ(common::realizations_needed(0.01, 0.0, 0.95, 0.8, true), 0);  // nothing to resolve
}

}  // namespace
