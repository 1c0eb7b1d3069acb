// absl::Status ↔ grpc::Status. Adapters convert here and nowhere else; the numeric codes coincide.
#ifndef LOSAE_COMMON_RUNTIME_GRPC_STATUS_H_
#define LOSAE_COMMON_RUNTIME_GRPC_STATUS_H_

#include <initializer_list>
#include <map>
#include <optional>
#include <string>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"
#include "grpcpp/support/status.h"

namespace losae::runtime {

// Messages longer than kMaxErrorMessageBytes are cut (on a UTF-8 boundary), saying so.
constexpr size_t kMaxErrorMessageBytes = 1024;
// The details attached below (ErrorInfo, RetryInfo, BadRequest, ResourceInfo) travel as the gRPC
// status's details (a google.rpc.Status in grpc-status-details-bin), as Google's APIs send them.
grpc::Status ToGrpcStatus(const absl::Status& status);

// `status` carrying a google.rpc.ErrorInfo: a stable `reason` a program can act on
// ("LEASE_HELD_BY_ANOTHER_CLIENT"), domain "losae.v1", and facts of this failure.
absl::Status WithErrorInfo(absl::Status status, absl::string_view reason,
                           const std::map<std::string, std::string>& metadata = {});
// ... carrying a google.rpc.RetryInfo: wait at least `delay` before the same call again.
absl::Status WithRetryInfo(absl::Status status, absl::Duration delay);
// ... carrying a google.rpc.BadRequest that names `field` of the request (added to those there).
absl::Status WithFieldViolation(absl::Status status, absl::string_view field,
                                absl::string_view description);
// INVALID_ARGUMENT with `message`, whose BadRequest names `field` with the same words.
absl::Status InvalidField(absl::string_view field, absl::string_view message);
// ... carrying a google.rpc.ResourceInfo: the resource ("losae.v1.Episode", its id) not found.
absl::Status WithResourceInfo(absl::Status status, absl::string_view resource_type,
                              absl::string_view resource_name);
// The details a server attached come back as the status's payloads (what the With* above set).
absl::Status FromGrpcStatus(const grpc::Status& status);
// The same, with the remote operation named in the message ("planning.PlanSearch: ...").
absl::Status FromGrpcStatus(const grpc::Status& status, absl::string_view operation);
// The details in a line for a person ("EPISODE_RUNNING (episode_id=ep-1); retry after 500ms;
// field stop_mass; losae.v1.Episode ep-1"); empty without any.
std::string DetailsText(const absl::Status& status);
// The ErrorInfo's reason, and its metadata into `*metadata` when given; none without one.
std::optional<std::string> ErrorReason(const absl::Status& status,
                                       std::map<std::string, std::string>* metadata = nullptr);

// `text` with network addresses taken out ("failed to connect to ipv4:10.0.0.5:50053" → "failed
// to connect to [address]"): IPv4 and bracketed IPv6 addresses with their port, gRPC's "ipv4:" /
// "ipv6:" / "unix:" targets, and each of `known` (a configured "planning:50054"). For messages a
// client sees; logs keep the addresses.
std::string WithoutAddresses(absl::string_view text, std::initializer_list<absl::string_view> known = {});

// go-grpc-prometheus spelling of a code: "OK", "Canceled", "InvalidArgument", ...
absl::string_view GrpcCodeName(grpc::StatusCode code);

}  // namespace losae::runtime

#endif  // LOSAE_COMMON_RUNTIME_GRPC_STATUS_H_
