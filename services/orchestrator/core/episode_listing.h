// What SearchOrchestrator and FleetService answer alike from an EpisodeStore: ListEpisodes (its
// filters checked, INVALID_ARGUMENT naming the field; one page and the token of the next), an
// episode not found, and new ids.
#ifndef LOSAE_SERVICES_ORCHESTRATOR_CORE_EPISODE_LISTING_H_
#define LOSAE_SERVICES_ORCHESTRATOR_CORE_EPISODE_LISTING_H_

#include <string>

#include "absl/status/statusor.h"
#include "losae/v1/orchestrator.pb.h"
#include "services/orchestrator/core/episode_store.h"

namespace losae::orchestrator {

absl::StatusOr<v1::ListEpisodesResponse> ListEpisodesPage(EpisodeStore& store,
                                                          const v1::ListEpisodesRequest& request);
// NOT_FOUND of an episode with its google.rpc.ResourceInfo; other errors as they are.
absl::Status EpisodeLookupError(const absl::Status& status, const std::string& episode_id);
// "PREFIX-YYYYMMDD-HHMMSS-xxxx", the UTC time and 16 random bits: an episode's ("ep"), an
// exploration's ("ex"), a fleet episode's ("fl") id.
std::string NewId(const char* prefix);

}  // namespace losae::orchestrator

#endif  // LOSAE_SERVICES_ORCHESTRATOR_CORE_EPISODE_LISTING_H_
