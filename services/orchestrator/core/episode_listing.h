// ListEpisodes served from an EpisodeStore: its filters checked (INVALID_ARGUMENT naming the
// field), one page, and the token of the next; what SearchOrchestrator and FleetService answer.
#ifndef LOSAE_SERVICES_ORCHESTRATOR_CORE_EPISODE_LISTING_H_
#define LOSAE_SERVICES_ORCHESTRATOR_CORE_EPISODE_LISTING_H_

#include "absl/status/statusor.h"
#include "losae/v1/orchestrator.pb.h"
#include "services/orchestrator/core/episode_store.h"

namespace losae::orchestrator {

absl::StatusOr<v1::ListEpisodesResponse> ListEpisodesPage(EpisodeStore& store,
                                                          const v1::ListEpisodesRequest& request);

}  // namespace losae::orchestrator

#endif  // LOSAE_SERVICES_ORCHESTRATOR_CORE_EPISODE_LISTING_H_
