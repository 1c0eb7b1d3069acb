#include "common/runtime/grpc_status.h"

#include <algorithm>
#include <optional>
#include <string>

#include "absl/strings/ascii.h"
#include "absl/strings/cord.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_replace.h"
#include "absl/strings/string_view.h"
#include "google/protobuf/any.pb.h"
#include "google/rpc/error_details.pb.h"
#include "google/rpc/status.pb.h"

namespace losae::runtime {
namespace {

bool KnownCode(int code) { return code >= 0 && code <= 16; }

constexpr char kErrorInfoUrl[] = "type.googleapis.com/google.rpc.ErrorInfo";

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
  const absl::optional<absl::Cord> info = status.GetPayload(kErrorInfoUrl);
  if (!info.has_value()) return grpc::Status(grpc_code, std::move(message));
  google::rpc::Status details;
  details.set_code(static_cast<int>(grpc_code));
  details.set_message(message);
  google::protobuf::Any* any = details.add_details();
  any->set_type_url(kErrorInfoUrl);
  any->set_value(std::string(*info));
  return grpc::Status(grpc_code, std::move(message), details.SerializeAsString());
}

absl::Status FromGrpcStatus(const grpc::Status& status) {
  if (status.ok()) return absl::OkStatus();
  const int code = static_cast<int>(status.error_code());
  return absl::Status(
      KnownCode(code) ? static_cast<absl::StatusCode>(code) : absl::StatusCode::kUnknown,
      status.error_message());
}

absl::Status FromGrpcStatus(const grpc::Status& status, absl::string_view operation) {
  absl::Status converted = FromGrpcStatus(status);
  if (converted.ok()) return converted;
  return absl::Status(converted.code(), absl::StrCat(operation, ": ", converted.message()));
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
