#include "common/runtime/grpc_status.h"

#include "google/rpc/error_details.pb.h"
#include "google/rpc/status.pb.h"
#include "gtest/gtest.h"

namespace losae::runtime {
namespace {

TEST(GrpcStatusTest, EveryCodeMapsBothWaysWithItsMessage) {
  for (int code = 0; code <= 16; ++code) {
    absl::Status status(static_cast<absl::StatusCode>(code), code == 0 ? "" : "why");
    grpc::Status converted = ToGrpcStatus(status);
    EXPECT_EQ(static_cast<int>(converted.error_code()), code);
    if (code != 0) {
      EXPECT_EQ(converted.error_message(), "why");
    }
    EXPECT_EQ(FromGrpcStatus(converted), status);
  }
}

// What a client decodes from grpc-status-details-bin: each detail once, in a fixed order, and two
// field violations of one request both.
TEST(GrpcStatusTest, DetailsTravelAsAGoogleRpcStatus) {
  absl::Status status = InvalidField("stop_mass", "stop_mass must be in (0, 1]");
  status = WithFieldViolation(status, "max_seconds", "must be >= 0");
  status = WithResourceInfo(status, "losae.v1.Episode", "ep-1");
  status = WithRetryInfo(status, absl::Milliseconds(1500));
  status = WithErrorInfo(status, "EPISODE_RUNNING", {{"episode_id", "ep-1"}});
  const grpc::Status converted = ToGrpcStatus(status);
  EXPECT_EQ(converted.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(converted.error_message(), "stop_mass must be in (0, 1]");
  google::rpc::Status details;
  ASSERT_TRUE(details.ParseFromString(converted.error_details()));
  EXPECT_EQ(details.code(), 3);
  EXPECT_EQ(details.message(), "stop_mass must be in (0, 1]");
  ASSERT_EQ(details.details_size(), 4);
  google::rpc::ErrorInfo info;
  ASSERT_TRUE(details.details(0).UnpackTo(&info));
  EXPECT_EQ(info.reason(), "EPISODE_RUNNING");
  EXPECT_EQ(info.domain(), "losae.v1");
  EXPECT_EQ(info.metadata().at("episode_id"), "ep-1");
  google::rpc::RetryInfo retry;
  ASSERT_TRUE(details.details(1).UnpackTo(&retry));
  EXPECT_EQ(retry.retry_delay().seconds(), 1);
  EXPECT_EQ(retry.retry_delay().nanos(), 500000000);
  google::rpc::BadRequest bad;
  ASSERT_TRUE(details.details(2).UnpackTo(&bad));
  ASSERT_EQ(bad.field_violations_size(), 2);
  EXPECT_EQ(bad.field_violations(0).field(), "stop_mass");
  EXPECT_EQ(bad.field_violations(0).description(), "stop_mass must be in (0, 1]");
  EXPECT_EQ(bad.field_violations(1).field(), "max_seconds");
  google::rpc::ResourceInfo resource;
  ASSERT_TRUE(details.details(3).UnpackTo(&resource));
  EXPECT_EQ(resource.resource_type(), "losae.v1.Episode");
  EXPECT_EQ(resource.resource_name(), "ep-1");

  // Without details: none sent; and nothing attaches to OK.
  EXPECT_TRUE(ToGrpcStatus(absl::NotFoundError("no")).error_details().empty());
  EXPECT_TRUE(WithRetryInfo(absl::OkStatus(), absl::Seconds(1)).ok());
}

TEST(GrpcStatusTest, ALongMessageIsCutOnACharacterBoundary) {
  // A megabyte id quoted back would overflow the client's metadata limit.
  const std::string id(1 << 20, 'x');
  const grpc::Status status = ToGrpcStatus(absl::NotFoundError("no episode \"" + id + "\""));
  EXPECT_EQ(status.error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_LT(status.error_message().size(), 1100u);
  EXPECT_NE(status.error_message().find("bytes, cut"), std::string::npos);
  // Not in the middle of a multi-byte character.
  std::string text;
  for (int i = 0; i < 1000; ++i) text += "\xC3\xA9";  // é
  const std::string cut = ToGrpcStatus(absl::InternalError(text)).error_message();
  EXPECT_EQ(cut.substr(0, 1024).size() % 2, 0u);
  EXPECT_EQ(cut.find("\xC3\xE2"), std::string::npos);
  EXPECT_EQ(ToGrpcStatus(absl::InternalError("short")).error_message(), "short");
}

TEST(GrpcStatusTest, OperationIsNamedInRemoteErrors) {
  absl::Status status = FromGrpcStatus(
      grpc::Status(grpc::StatusCode::UNAVAILABLE, "connection refused"), "planning.PlanSearch");
  EXPECT_EQ(status.code(), absl::StatusCode::kUnavailable);
  EXPECT_EQ(status.message(), "planning.PlanSearch: connection refused");
  EXPECT_TRUE(FromGrpcStatus(grpc::Status::OK, "x").ok());
}

TEST(GrpcStatusTest, CodeNamesFollowGoGrpcPrometheus) {
  EXPECT_EQ(GrpcCodeName(grpc::StatusCode::OK), "OK");
  EXPECT_EQ(GrpcCodeName(grpc::StatusCode::CANCELLED), "Canceled");
  EXPECT_EQ(GrpcCodeName(grpc::StatusCode::INVALID_ARGUMENT), "InvalidArgument");
  EXPECT_EQ(GrpcCodeName(grpc::StatusCode::UNAVAILABLE), "Unavailable");
  EXPECT_EQ(GrpcCodeName(grpc::StatusCode::FAILED_PRECONDITION), "FailedPrecondition");
  EXPECT_EQ(GrpcCodeName(grpc::StatusCode::UNAUTHENTICATED), "Unauthenticated");
}

TEST(WithoutAddressesTest, TakesOutEveryKindOfAddressAndKeepsTheRest) {
  EXPECT_EQ(WithoutAddresses("failed to connect to all addresses; last error: UNKNOWN: "
                             "ipv4:127.0.0.1:50053: Failed to connect to remote host"),
            "failed to connect to all addresses; last error: UNKNOWN: [address]: Failed to "
            "connect to remote host");
  EXPECT_EQ(WithoutAddresses("perception at 10.1.2.3:50052: down"), "perception at [address]: down");
  EXPECT_EQ(WithoutAddresses("peer [::1]:50054 reset"), "peer [address] reset");
  EXPECT_EQ(WithoutAddresses("cannot reach planning:50054 (refused)", {"planning:50054"}),
            "cannot reach [address] (refused)");
  EXPECT_EQ(WithoutAddresses("socket unix:/run/losae.sock closed"), "socket [address] closed");
  // Numbers that are not addresses stay.
  EXPECT_EQ(WithoutAddresses("3 of 7 stops, version 1.2.3, at 0.5 m."),
            "3 of 7 stops, version 1.2.3, at 0.5 m.");
  EXPECT_EQ(WithoutAddresses("ended at 192.168.0.10."), "ended at [address].");
}

}  // namespace
}  // namespace losae::runtime
