// libFuzzer: a FindObject request as the wire brings it (any bytes protobuf parses), through the
// orchestrator's request checks. No input may crash them, and a refusal names what is wrong.
#include <cstddef>
#include <cstdint>

#include "losae/v1/orchestrator.pb.h"
#include "services/orchestrator/service/find_request.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  losae::v1::FindObjectRequest request;
  if (!request.ParseFromArray(data, static_cast<int>(size))) return 0;
  const absl::Status status = losae::orchestrator::ValidateFind(request);
  if (!status.ok() && (status.code() != absl::StatusCode::kInvalidArgument || status.message().empty()))
    __builtin_trap();
  return 0;
}
