// rl/action_box.hpp: centre and half-width, validation.
#include "cemsac/rl/action_box.hpp"

#include <gtest/gtest.h>

namespace cemsac::rl {
namespace {

TEST(ActionBox, CentreHalfWidthAndSymmetric) {
  ActionBox b{{-1.0, 0.0}, {3.0, 0.4}};
  EXPECT_DOUBLE_EQ(b.centre(0), 1.0);
  EXPECT_DOUBLE_EQ(b.halfWidth(0), 2.0);
  EXPECT_DOUBLE_EQ(b.centre(1), 0.2);
  const ActionBox h = ActionBox::symmetric(17, 0.4);
  EXPECT_EQ(h.dim(), 17);
  EXPECT_DOUBLE_EQ(h.halfWidth(16), 0.4);
  EXPECT_DOUBLE_EQ(h.centre(3), 0.0);
  EXPECT_NO_THROW(h.validate());
}

TEST(ActionBox, ValidateRejectsBadBoxes) {
  EXPECT_THROW(ActionBox().validate(), std::invalid_argument);
  EXPECT_THROW((ActionBox{{0.0}, {0.0}}).validate(), std::invalid_argument);
  EXPECT_THROW((ActionBox{{0.0, 1.0}, {1.0}}).validate(), std::invalid_argument);
  try {
    (ActionBox{{-1.0, 2.0}, {1.0, 1.0}}).validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("dimension 1 has low = 2, high = 1"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace cemsac::rl
