#include "common/runtime/grpc_status.h"

#include <algorithm>
#include <optional>
#include <string>
#include <vector>

#include "absl/strings/ascii.h"
#include "absl/strings/cord.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_replace.h"
#include "absl/strings/string_view.h"
#include "google/protobuf/any.pb.h"
#include "google/rpc/error_details.pb.h"
#include "google/rpc/status.pb.h"

namespace losae::runtime {
namespace {

bool KnownCode(int code) { return code >= 0 && code <= 16; }

constexpr char kErrorInfoUrl[] = "type.googleapis.com/google.rpc.ErrorInfo";
constexpr char kRetryInfoUrl[] = "type.googleapis.com/google.rpc.RetryInfo";
constexpr char kBadRequestUrl[] = "type.googleapis.com/google.rpc.BadRequest";
constexpr char kResourceInfoUrl[] = "type.googleapis.com/google.rpc.ResourceInfo";
// In the order a client reads them: why, when to retry, what to fix, what was missing.
constexpr const char* kDetailUrls[] = {kErrorInfoUrl, kRetryInfoUrl, kBadRequestUrl,
                                       kResourceInfoUrl};

// The detail of type T the status carries at `url`, or none.
template <typename T>
std::optional<T> Detail(const absl::Status& status, const char* url) {
  const absl::optional<absl::Cord> payload = status.GetPayload(url);
  T detail;
  if (!payload.has_value() || !detail.ParseFromString(std::string(*payload))) return std::nullopt;
  return detail;
}

}  // namespace

absl::Status WithErrorInfo(absl::Status status, absl::string_view reason,
                           const std::map<std::string, std::string>& metadata) {
  if (status.ok()) return status;
  google::rpc::ErrorInfo info;
  info.set_reason(std::string(reason));
  info.set_domain("losae.v1");
  for (const auto& [key, value] : metadata) (*info.mutable_metadata())[key] = value;
  status.SetPayload(kErrorInfoUrl, absl::Cord(info.SerializeAsString()));
  return status;
}

absl::Status WithRetryInfo(absl::Status status, absl::Duration delay) {
  if (status.ok()) return status;
  google::rpc::RetryInfo info;
  const int64_t nanos = absl::ToInt64Nanoseconds(std::max(delay, absl::ZeroDuration()));
  info.mutable_retry_delay()->set_seconds(nanos / 1000000000);
  info.mutable_retry_delay()->set_nanos(static_cast<int32_t>(nanos % 1000000000));
  status.SetPayload(kRetryInfoUrl, absl::Cord(info.SerializeAsString()));
  return status;
}

absl::Status WithFieldViolation(absl::Status status, absl::string_view field,
                                absl::string_view description) {
  if (status.ok()) return status;
  google::rpc::BadRequest request =
      Detail<google::rpc::BadRequest>(status, kBadRequestUrl).value_or(google::rpc::BadRequest());
  google::rpc::BadRequest::FieldViolation* violation = request.add_field_violations();
  violation->set_field(std::string(field));
  violation->set_description(std::string(description));
  status.SetPayload(kBadRequestUrl, absl::Cord(request.SerializeAsString()));
  return status;
}

absl::Status InvalidField(absl::string_view field, absl::string_view message) {
  return WithFieldViolation(absl::InvalidArgumentError(message), field, message);
}

absl::Status WithResourceInfo(absl::Status status, absl::string_view resource_type,
                              absl::string_view resource_name) {
  if (status.ok()) return status;
  google::rpc::ResourceInfo info;
  info.set_resource_type(std::string(resource_type));
  info.set_resource_name(std::string(resource_name));
  status.SetPayload(kResourceInfoUrl, absl::Cord(info.SerializeAsString()));
  return status;
}

grpc::Status ToGrpcStatus(const absl::Status& status) {
  if (status.ok()) return grpc::Status::OK;
  const int code = static_cast<int>(status.code());
  // The message travels in a trailer: a long one (a megabyte id quoted back, say) would overflow
  // the client's metadata limit and arrive as RESOURCE_EXHAUSTED instead of the real error.
  std::string message(status.message());
  if (message.size() > kMaxErrorMessageBytes) {
    size_t cut = kMaxErrorMessageBytes;
    while (cut > 0 && (static_cast<unsigned char>(message[cut]) & 0xC0) == 0x80) --cut;
    message = absl::StrCat(message.substr(0, cut), "… (", message.size(), " bytes, cut)");
  }
  const grpc::StatusCode grpc_code =
      KnownCode(code) ? static_cast<grpc::StatusCode>(code) : grpc::StatusCode::UNKNOWN;
  google::rpc::Status details;
  for (const char* url : kDetailUrls) {
    const absl::optional<absl::Cord> payload = status.GetPayload(url);
    if (!payload.has_value()) continue;
    google::protobuf::Any* any = details.add_details();
    any->set_type_url(url);
    any->set_value(std::string(*payload));
  }
  if (details.details().empty()) return grpc::Status(grpc_code, std::move(message));
  details.set_code(static_cast<int>(grpc_code));
  details.set_message(message);
  return grpc::Status(grpc_code, std::move(message), details.SerializeAsString());
}

absl::Status FromGrpcStatus(const grpc::Status& status) {
  if (status.ok()) return absl::OkStatus();
  const int code = static_cast<int>(status.error_code());
  absl::Status converted(
      KnownCode(code) ? static_cast<absl::StatusCode>(code) : absl::StatusCode::kUnknown,
      status.error_message());
  google::rpc::Status details;
  if (!status.error_details().empty() && details.ParseFromString(status.error_details())) {
    for (const google::protobuf::Any& any : details.details()) {
      for (const char* url : kDetailUrls) {
        if (any.type_url() == url) converted.SetPayload(url, absl::Cord(any.value()));
      }
    }
  }
  return converted;
}

absl::Status FromGrpcStatus(const grpc::Status& status, absl::string_view operation) {
  absl::Status converted = FromGrpcStatus(status);
  if (converted.ok()) return converted;
  absl::Status named(converted.code(), absl::StrCat(operation, ": ", converted.message()));
  converted.ForEachPayload([&](absl::string_view url, const absl::Cord& payload) {
    named.SetPayload(url, payload);
  });
  return named;
}

std::string DetailsText(const absl::Status& status) {
  std::vector<std::string> parts;
  if (const auto info = Detail<google::rpc::ErrorInfo>(status, kErrorInfoUrl)) {
    std::map<std::string, std::string> sorted(info->metadata().begin(), info->metadata().end());
    std::vector<std::string> facts;
    for (const auto& [key, value] : sorted) facts.push_back(absl::StrCat(key, "=", value));
    parts.push_back(facts.empty()
                        ? info->reason()
                        : absl::StrCat(info->reason(), " (", absl::StrJoin(facts, ", "), ")"));
  }
  if (const auto retry = Detail<google::rpc::RetryInfo>(status, kRetryInfoUrl)) {
    const absl::Duration delay = absl::Seconds(retry->retry_delay().seconds()) +
                                 absl::Nanoseconds(retry->retry_delay().nanos());
    parts.push_back(absl::StrCat("retry after ",
                                 absl::FormatDuration(absl::Ceil(delay, absl::Milliseconds(1)))));
  }
  if (const auto request = Detail<google::rpc::BadRequest>(status, kBadRequestUrl)) {
    for (const auto& violation : request->field_violations())
      parts.push_back(absl::StrCat("field ", violation.field()));
  }
  if (const auto resource = Detail<google::rpc::ResourceInfo>(status, kResourceInfoUrl))
    parts.push_back(absl::StrCat(resource->resource_type(), " ", resource->resource_name()));
  return absl::StrJoin(parts, "; ");
}

std::optional<std::string> ErrorReason(const absl::Status& status,
                                       std::map<std::string, std::string>* metadata) {
  const auto info = Detail<google::rpc::ErrorInfo>(status, kErrorInfoUrl);
  if (!info.has_value()) return std::nullopt;
  if (metadata != nullptr) metadata->insert(info->metadata().begin(), info->metadata().end());
  return info->reason();
}

std::string WithoutAddresses(absl::string_view text, std::initializer_list<absl::string_view> known) {
  std::string out(text);
  for (absl::string_view address : known) {
    if (!address.empty()) out = absl::StrReplaceAll(out, {{address, "[address]"}});
  }
  const std::string kAddress = "[address]";
  std::string result;
  const auto is_host_char = [](char c) {
    return absl::ascii_isxdigit(static_cast<unsigned char>(c)) || c == '.' || c == ':';
  };
  size_t i = 0;
  while (i < out.size()) {
    // gRPC's targets: "ipv4:1.2.3.4:50053", "ipv6:[::1]:50053" (the address itself follows),
    // "unix:/run/x.sock".
    if (absl::StartsWith(absl::string_view(out).substr(i), "ipv4:") ||
        absl::StartsWith(absl::string_view(out).substr(i), "ipv6:")) {
      i += 5;
      continue;
    }
    if (absl::StartsWith(absl::string_view(out).substr(i), "unix:")) {
      size_t end = i + 5;
      while (end < out.size() && !absl::ascii_isspace(static_cast<unsigned char>(out[end])) &&
             out[end] != ',' && out[end] != ';' && out[end] != ')' && out[end] != '"')
        ++end;
      result.append(kAddress);
      i = end;
      continue;
    }
    if (out[i] == '[') {  // "[::1]:50053"
      const size_t close = out.find(']', i);
      if (close != std::string::npos && close - i > 2 &&
          std::all_of(out.begin() + static_cast<long>(i) + 1, out.begin() + static_cast<long>(close),
                      is_host_char)) {
        size_t end = close + 1;
        if (end < out.size() && out[end] == ':') {
          ++end;
          while (end < out.size() && absl::ascii_isdigit(static_cast<unsigned char>(out[end]))) ++end;
        }
        result.append(kAddress);
        i = end;
        continue;
      }
    }
    if (absl::ascii_isdigit(static_cast<unsigned char>(out[i])) &&
        (i == 0 || !absl::ascii_isalnum(static_cast<unsigned char>(out[i - 1])))) {
      // A dotted quad, with its port if any: "127.0.0.1:50052".
      size_t end = i;
      int dots = 0;
      while (end < out.size() &&
             (absl::ascii_isdigit(static_cast<unsigned char>(out[end])) || out[end] == '.')) {
        if (out[end] == '.') ++dots;
        ++end;
      }
      while (end > i && out[end - 1] == '.') {  // a full stop ending the sentence
        --end;
        --dots;
      }
      if (dots == 3) {
        if (end < out.size() && out[end] == ':' && end + 1 < out.size() &&
            absl::ascii_isdigit(static_cast<unsigned char>(out[end + 1]))) {
          ++end;
          while (end < out.size() && absl::ascii_isdigit(static_cast<unsigned char>(out[end]))) ++end;
        }
        result.append(kAddress);
        i = end;
        continue;
      }
      result.append(out, i, end - i);
      i = end;
      continue;
    }
    result.push_back(out[i]);
    ++i;
  }
  return result;
}

absl::string_view GrpcCodeName(grpc::StatusCode code) {
  switch (code) {
    case grpc::StatusCode::OK:
      return "OK";
    case grpc::StatusCode::CANCELLED:
      return "Canceled";
    case grpc::StatusCode::UNKNOWN:
      return "Unknown";
    case grpc::StatusCode::INVALID_ARGUMENT:
      return "InvalidArgument";
    case grpc::StatusCode::DEADLINE_EXCEEDED:
      return "DeadlineExceeded";
    case grpc::StatusCode::NOT_FOUND:
      return "NotFound";
    case grpc::StatusCode::ALREADY_EXISTS:
      return "AlreadyExists";
    case grpc::StatusCode::PERMISSION_DENIED:
      return "PermissionDenied";
    case grpc::StatusCode::RESOURCE_EXHAUSTED:
      return "ResourceExhausted";
    case grpc::StatusCode::FAILED_PRECONDITION:
      return "FailedPrecondition";
    case grpc::StatusCode::ABORTED:
      return "Aborted";
    case grpc::StatusCode::OUT_OF_RANGE:
      return "OutOfRange";
    case grpc::StatusCode::UNIMPLEMENTED:
      return "Unimplemented";
    case grpc::StatusCode::INTERNAL:
      return "Internal";
    case grpc::StatusCode::UNAVAILABLE:
      return "Unavailable";
    case grpc::StatusCode::DATA_LOSS:
      return "DataLoss";
    case grpc::StatusCode::UNAUTHENTICATED:
      return "Unauthenticated";
    default:
      return "Unknown";
  }
}

}  // namespace losae::runtime
