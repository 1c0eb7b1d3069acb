#include "common/search/confirmation.h"

#include <cmath>

#include "gtest/gtest.h"

namespace losae::search {
namespace {

TEST(ConfirmationTest, TheSecondLookIsTakenFromCloserOnTheLineItWasSeenAlong) {
  const ConfirmationConfig config;
  // Seen from 4 m east, 1.5 m up: looked at again along the same line of sight, the camera
  // view_range_m from it (lower, as the line is), the body behind the camera by the hand's reach.
  const std::optional<ConfirmationView> closer =
      ConfirmationViewpoint(config, {4, 0, 1.5}, {0, 0, 0});
  ASSERT_TRUE(closer.has_value());
  const double first = std::hypot(4.0, 1.5);
  const double r = config.view_range_m;
  EXPECT_NEAR(closer->body.x, r * 4 / first + config.hand_forward_m, 1e-12);
  EXPECT_NEAR(closer->body.y, 0, 1e-12);
  EXPECT_NEAR(closer->hand_height_m, std::max(0.3, r * 1.5 / first), 1e-12);
  // Over something, from high up: the hand stays high on the line it saw along.
  const std::optional<ConfirmationView> over =
      ConfirmationViewpoint(config, {0, 2, 1.5}, {0, 0, 0.0});
  ASSERT_TRUE(over.has_value());
  EXPECT_GT(over->hand_height_m, 0.35);
  // Seen from about that close already: from where the robot stands, frames read anew.
  EXPECT_FALSE(ConfirmationViewpoint(config, {0.8, 0.3, 0.6}, {0, 0, 0}).has_value());
  EXPECT_FALSE(ConfirmationViewpoint(config, {0, 0, 0}, {0, 0, 0}).has_value());
}

// The view again from where the robot stands: the camera where the first one was (a view with
// the hand to one side saw past what stands in front of the candidate), aimed along its line.
TEST(ConfirmationTest, TheSameViewAgainPutsTheCameraWhereTheFirstWas) {
  const ConfirmationView again = SameViewAgain({2.0, 0.5, 1.2}, {0.6, 0.8, 0});
  EXPECT_FALSE(again.walk);
  ASSERT_TRUE(again.camera.has_value());
  EXPECT_DOUBLE_EQ(again.camera->x, 2.0);
  EXPECT_DOUBLE_EQ(again.camera->y, 0.5);
  EXPECT_DOUBLE_EQ(again.camera->z, 1.2);
  ASSERT_TRUE(again.aim.has_value());
  EXPECT_DOUBLE_EQ(again.aim->x, 2.6);
  EXPECT_DOUBLE_EQ(again.aim->y, 1.3);
  EXPECT_DOUBLE_EQ(again.hand_height_m, 1.2);
}

TEST(ConfirmationTest, TheSamePlaceAndRejectedCandidates) {
  const ConfirmationConfig config;
  EXPECT_TRUE(SamePlace(config, {1, 1, 0}, {1.1, 1.15, 0.3}));  // one thing read a little higher
  EXPECT_FALSE(SamePlace(config, {1, 1, 0}, {1.1, 1.1, 0.9}));   // on the table above it
  EXPECT_FALSE(SamePlace(config, {1, 1, 0}, {1.4, 1, 0}));       // put down beside it
  // What the candidate was read from is where it was read; a box beside it is not.
  EXPECT_TRUE(SameThing(config, {1, 1, 0.2}, {1.05, 0.95, 0.25}));
  EXPECT_FALSE(SameThing(config, {1, 1, 0.2}, {1.15, 1, 0.2}));
  EXPECT_FALSE(SameThing(config, {1, 1, 0.2}, {1, 1, 0.4}));  // the box it lies on
  const std::vector<geometry::Vec3> rejected = {{5, 5, 0}, {-2, 0, 0}};
  EXPECT_TRUE(Rejected(config, rejected, {-2.1, 0.1, 0.3}));
  EXPECT_FALSE(Rejected(config, rejected, {0, 0, 0}));
  EXPECT_FALSE(Rejected(config, {}, {0, 0, 0}));
}

// A place rejected at one visit is not checked again there; a later visit checks it once more,
// and a second rejection holds for the episode.
TEST(ConfirmationTest, ARejectedPlaceIsCheckedOnceMoreAtALaterVisit) {
  ConfirmationConfig config;
  RejectedPlaces rejected;
  EXPECT_TRUE(rejected.NotCheckedAt(config, 3).empty());
  rejected.Reject(config, {2, 1, 1.2}, 3);
  EXPECT_EQ(rejected.NotCheckedAt(config, 3).size(), 1u);
  EXPECT_TRUE(rejected.NotCheckedAt(config, 9).empty());
  rejected.Reject(config, {2.05, 1, 1.25}, 9);  // the same place, read again at visit 9
  for (int visit : {9, 12}) {
    ASSERT_EQ(rejected.NotCheckedAt(config, visit).size(), 1u) << visit;
    EXPECT_TRUE(Rejected(config, rejected.NotCheckedAt(config, visit), {2, 1, 1.2}));
  }
  // Another place is its own.
  rejected.Reject(config, {6, 1, 0}, 12);
  EXPECT_EQ(rejected.NotCheckedAt(config, 12).size(), 2u);
  EXPECT_EQ(rejected.NotCheckedAt(config, 13).size(), 1u);
  // One rejection for the episode: the first holds everywhere.
  config.rejections_per_place = 1;
  RejectedPlaces once;
  once.Reject(config, {2, 1, 1.2}, 3);
  EXPECT_EQ(once.NotCheckedAt(config, 9).size(), 1u);
}

TEST(ConfirmationTest, ConfigurationIsChecked) {
  EXPECT_TRUE(ConfirmationConfig{}.Validate().ok());
  ConfirmationConfig config;
  config.needed = 4;  // more than the frames
  EXPECT_EQ(config.Validate().code(), absl::StatusCode::kInvalidArgument);
  config = {};
  config.view_range_m = 0;
  EXPECT_EQ(config.Validate().code(), absl::StatusCode::kInvalidArgument);
  config = {};
  config.hand_forward_m = -1;
  EXPECT_EQ(config.Validate().code(), absl::StatusCode::kInvalidArgument);
  config = {};
  config.rejections_per_place = 0;
  EXPECT_EQ(config.Validate().code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace losae::search
