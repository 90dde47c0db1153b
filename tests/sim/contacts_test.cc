#include "sim/contacts.h"

#include <gtest/gtest.h>

#include <stdexcept>

namespace ramone::sim {
namespace {

TEST(ContactsTest, ErpCfmFollowTheOdeManualFormula) {
  const double h = 0.0005;
  const double k = 1e5;
  const double c = 1e3;
  const SoftContact s = ErpCfm(k, c, h);
  EXPECT_DOUBLE_EQ(s.erp, h * k / (h * k + c));
  EXPECT_DOUBLE_EQ(s.cfm, 1.0 / (h * k + c));
  // Back out the spring and damper from ERP/CFM: k = ERP / (h CFM), c = (1 - ERP) / CFM.
  EXPECT_NEAR(s.erp / (h * s.cfm), k, 1e-6 * k);
  EXPECT_NEAR((1.0 - s.erp) / s.cfm, c, 1e-6 * c);
}

TEST(ContactsTest, RejectsBadValues) {
  EXPECT_THROW(ErpCfm(0.0, 1.0, 0.001), std::invalid_argument);
  EXPECT_THROW(ErpCfm(1.0, -1.0, 0.001), std::invalid_argument);
  EXPECT_THROW(ErpCfm(1.0, 1.0, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace ramone::sim
