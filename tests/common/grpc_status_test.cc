#include "common/runtime/grpc_status.h"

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
