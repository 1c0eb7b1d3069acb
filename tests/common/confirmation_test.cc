#include "common/search/confirmation.h"

#include <cmath>

#include "gtest/gtest.h"

namespace losae::search {
namespace {

TEST(ConfirmationTest, TheSecondLookIsTakenFromCloserOnTheLineItWasSeenAlong) {
  const ConfirmationConfig config;
  // Seen from 4 m east: looked at again from 1 m east of it, on the same line of sight.
  const std::optional<geometry::Vec3> closer = ConfirmationViewpoint(config, {4, 0, 1.5}, {0, 0, 0});
  ASSERT_TRUE(closer.has_value());
  EXPECT_NEAR(closer->x, config.view_distance_m, 1e-12);
  EXPECT_NEAR(closer->y, 0, 1e-12);
  // Seen from about that close already: from where the robot stands, frames read anew.
  EXPECT_FALSE(ConfirmationViewpoint(config, {1.2, 0.3, 1.5}, {0, 0, 0}).has_value());
  EXPECT_FALSE(ConfirmationViewpoint(config, {0, 0, 0}, {0, 0, 0}).has_value());
}

TEST(ConfirmationTest, TheSamePlaceAndRejectedCandidates) {
  const ConfirmationConfig config;
  EXPECT_TRUE(SamePlace(config, {1, 1, 0}, {1.3, 1.2, 0.5}));  // height does not matter
  EXPECT_FALSE(SamePlace(config, {1, 1, 0}, {1.6, 1, 0}));
  const std::vector<geometry::Vec3> rejected = {{5, 5, 0}, {-2, 0, 0}};
  EXPECT_TRUE(Rejected(config, rejected, {-2.2, 0.1, 0.4}));
  EXPECT_FALSE(Rejected(config, rejected, {0, 0, 0}));
  EXPECT_FALSE(Rejected(config, {}, {0, 0, 0}));
}

TEST(ConfirmationTest, ConfigurationIsChecked) {
  EXPECT_TRUE(ConfirmationConfig{}.Validate().ok());
  ConfirmationConfig config;
  config.needed = 4;  // more than the frames
  EXPECT_EQ(config.Validate().code(), absl::StatusCode::kInvalidArgument);
  config = {};
  config.view_distance_m = 0;
  EXPECT_EQ(config.Validate().code(), absl::StatusCode::kInvalidArgument);
  config = {};
  config.hand_height_m = 3;
  EXPECT_EQ(config.Validate().code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace losae::search
