// absl::Status ↔ grpc::Status. Adapters convert here and nowhere else; the numeric codes coincide.
#ifndef LOSAE_COMMON_RUNTIME_GRPC_STATUS_H_
#define LOSAE_COMMON_RUNTIME_GRPC_STATUS_H_

#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "grpcpp/support/status.h"

namespace losae::runtime {

// Messages longer than kMaxErrorMessageBytes are cut (on a UTF-8 boundary), saying so.
constexpr size_t kMaxErrorMessageBytes = 1024;
grpc::Status ToGrpcStatus(const absl::Status& status);
absl::Status FromGrpcStatus(const grpc::Status& status);
// The same, with the remote operation named in the message ("planning.PlanSearch: ...").
absl::Status FromGrpcStatus(const grpc::Status& status, absl::string_view operation);

// go-grpc-prometheus spelling of a code: "OK", "Canceled", "InvalidArgument", ...
absl::string_view GrpcCodeName(grpc::StatusCode code);

}  // namespace losae::runtime

#endif  // LOSAE_COMMON_RUNTIME_GRPC_STATUS_H_
