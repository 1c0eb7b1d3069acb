// The google.rpc details a server attached to a status (grpc-status-details-bin), as a client
// reads them: the first detail of type `Detail`, or none.
#ifndef LOSAE_TESTS_TESTING_ERROR_DETAILS_H_
#define LOSAE_TESTS_TESTING_ERROR_DETAILS_H_

#include <optional>

#include "google/rpc/error_details.pb.h"
#include "google/rpc/status.pb.h"
#include "grpcpp/support/status.h"

namespace losae::testing {

template <typename Detail>
std::optional<Detail> DetailOf(const grpc::Status& status) {
  google::rpc::Status details;
  if (status.error_details().empty() || !details.ParseFromString(status.error_details()))
    return std::nullopt;
  for (const google::protobuf::Any& any : details.details()) {
    Detail detail;
    if (any.UnpackTo(&detail)) return detail;
  }
  return std::nullopt;
}

}  // namespace losae::testing

#endif  // LOSAE_TESTS_TESTING_ERROR_DETAILS_H_
