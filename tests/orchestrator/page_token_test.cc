#include "services/orchestrator/core/page_token.h"

#include "gtest/gtest.h"

namespace losae::orchestrator {
namespace {

TEST(PageTokenTest, RoundTripsAndIsBoundToItsFilters) {
  const std::string filters = FilterFingerprint("episodes|0|nails");
  const std::string token = EncodePageToken({1765800000.25, "ep-x|y", 42}, filters);
  absl::StatusOr<PagePosition> back = DecodePageToken(token, filters);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_DOUBLE_EQ(back->started, 1765800000.25);
  EXPECT_EQ(back->id, "ep-x|y");
  EXPECT_EQ(back->object_id, 42);
  // Asked again with other filters, or made up: refused, saying what to do.
  EXPECT_EQ(DecodePageToken(token, FilterFingerprint("episodes|0|bucket")).status().code(),
            absl::StatusCode::kInvalidArgument);
  for (const std::string& bad : {std::string("garbage!"), std::string("cDF8"),
                                 std::string(5000, 'A'), token.substr(0, token.size() / 2)}) {
    absl::StatusOr<PagePosition> decoded = DecodePageToken(bad, filters);
    ASSERT_FALSE(decoded.ok()) << bad;
    EXPECT_NE(decoded.status().message().find("page_token"), std::string::npos);
  }
}

TEST(PageTokenTest, PageSizeFollowsAip158) {
  EXPECT_EQ(*PageSize(0, 50), 50);
  EXPECT_EQ(*PageSize(7, 50), 7);
  EXPECT_EQ(*PageSize(5000, 50), 1000);
  EXPECT_EQ(PageSize(-1, 50).status().code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace losae::orchestrator
