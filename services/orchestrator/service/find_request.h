// FindObject's request checks, apart from the service so that they are unit-tested and fuzzed
// (tests/fuzz/find_request_fuzz.cc) without a server.
#ifndef LOSAE_SERVICES_ORCHESTRATOR_SERVICE_FIND_REQUEST_H_
#define LOSAE_SERVICES_ORCHESTRATOR_SERVICE_FIND_REQUEST_H_

#include "absl/status/status.h"
#include "losae/v1/orchestrator.pb.h"

namespace losae::orchestrator {

// INVALID_ARGUMENT naming the field: the target label, the method (a planning objective), the
// confidence and stop mass, the solver and the side-view policy.
absl::Status ValidateFind(const v1::FindObjectRequest& request);

}  // namespace losae::orchestrator

#endif  // LOSAE_SERVICES_ORCHESTRATOR_SERVICE_FIND_REQUEST_H_
