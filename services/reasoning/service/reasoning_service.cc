#include "services/reasoning/service/reasoning_service.h"

#include <algorithm>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "common/logging/log.h"
#include "common/runtime/grpc_status.h"
#include "grpcpp/server_context.h"
#include "services/reasoning/core/request_validation.h"

namespace losae::reasoning {
namespace {

std::vector<std::string> Labels(const google::protobuf::RepeatedPtrField<std::string>& labels) {
  return std::vector<std::string>(labels.begin(), labels.end());
}

void FillScores(const ScoreResult& result,
                google::protobuf::RepeatedPtrField<v1::ScoredObject>* out) {
  for (const LabelScore& s : result.scores) {
    v1::ScoredObject* score = out->Add();
    score->set_label(s.label);
    score->set_probability(s.probability);
    score->set_mean_logprob(s.mean_logprob);
    score->set_answer(s.answer);
    score->set_cached(s.cached);
    score->set_token_count(s.token_count);
    score->set_error(s.error);
  }
}

// backend_used, model, degraded and degraded_reason are the same on every response.
template <typename Result, typename Response>
void SetProvenance(const Result& result, Response* response) {
  response->set_backend_used(result.backend);
  response->set_model(result.model);
  response->set_degraded(result.degraded);
  response->set_degraded_reason(result.degraded_reason);
}

}  // namespace

absl::StatusOr<ReasoningServiceImpl::Query> ReasoningServiceImpl::Prepare(
    const grpc::ServerContext& context, const std::string& target,
    const google::protobuf::RepeatedPtrField<std::string>& labels, absl::string_view field,
    const std::string& backend) const {
  absl::StatusOr<std::vector<std::string>> distinct = ValidateQuery(target, Labels(labels), field);
  if (!distinct.ok()) return distinct.status();
  absl::StatusOr<Scorer*> scorer = scorers_.Get(backend);
  if (!scorer.ok()) return scorer.status();
  return Query{*scorer, *std::move(distinct), Deadline(context)};
}

absl::Time ReasoningServiceImpl::Deadline(const grpc::ServerContext& context) const {
  const absl::Time now = absl::Now();
  const absl::Time own = now + default_deadline_;
  const absl::Time client = absl::FromChrono(context.deadline());
  // Part of the caller's time is kept back for the offline fallback and the answer itself.
  const absl::Duration reserve = std::max(absl::Milliseconds(250), (client - now) / 10);
  return std::min(own, client - reserve);
}

grpc::Status ReasoningServiceImpl::ScoreObjects(grpc::ServerContext* context,
                                                const v1::ScoreObjectsRequest* request,
                                                v1::ScoreObjectsResponse* response) {
  if (grpc::Status admitted = runtime::Admit(gate_, *context); !admitted.ok()) return admitted;
  absl::StatusOr<Query> query = Prepare(*context, request->target_label(), request->seen_labels(),
                                        "seen_labels", request->backend());
  if (!query.ok()) return runtime::ToGrpcStatus(query.status());
  std::vector<std::vector<std::string>> places;
  for (const v1::LabelGroup& place : request->places()) places.push_back(Labels(place.labels()));
  if (absl::Status status = ValidatePlaces(places); !status.ok()) {
    return runtime::ToGrpcStatus(status);
  }
  absl::StatusOr<ScoreResult> result = query->scorer->ScoreObjectsInPlaces(
      request->target_label(), query->labels, places, query->deadline);
  if (!result.ok()) return runtime::ToGrpcStatus(result.status());
  FillScores(*result, response->mutable_scores());
  SetProvenance(*result, response);
  if (result->degraded) {
    log::Warning("degraded answer",
                 {{"backend", result->backend}, {"reason", result->degraded_reason}});
  }
  return grpc::Status::OK;
}

grpc::Status ReasoningServiceImpl::ScoreRooms(grpc::ServerContext* context,
                                              const v1::ScoreRoomsRequest* request,
                                              v1::ScoreRoomsResponse* response) {
  if (grpc::Status admitted = runtime::Admit(gate_, *context); !admitted.ok()) return admitted;
  absl::StatusOr<Query> query = Prepare(*context, request->target_label(), request->room_names(),
                                        "room_names", request->backend());
  if (!query.ok()) return runtime::ToGrpcStatus(query.status());
  absl::StatusOr<ScoreResult> result =
      query->scorer->ScoreRooms(request->target_label(), query->labels, query->deadline);
  if (!result.ok()) return runtime::ToGrpcStatus(result.status());
  for (const LabelScore& s : result->scores) {
    v1::RoomScore* room = response->add_scores();
    room->set_room(s.label);
    room->set_probability(s.probability);
    room->set_answer(s.answer);
    room->set_cached(s.cached);
    room->set_error(s.error);
  }
  SetProvenance(*result, response);
  return grpc::Status::OK;
}

grpc::Status ReasoningServiceImpl::Similarity(grpc::ServerContext* context,
                                              const v1::SimilarityRequest* request,
                                              v1::SimilarityResponse* response) {
  if (grpc::Status admitted = runtime::Admit(gate_, *context); !admitted.ok()) return admitted;
  absl::StatusOr<Query> query =
      Prepare(*context, request->target_label(), request->labels(), "labels", request->backend());
  if (!query.ok()) return runtime::ToGrpcStatus(query.status());
  absl::StatusOr<SimilarityResult> result =
      query->scorer->Similarity(request->target_label(), query->labels, query->deadline);
  if (!result.ok()) return runtime::ToGrpcStatus(result.status());
  for (const LabelSimilarity& s : result->similarities) {
    v1::LabelSimilarity* out = response->add_similarities();
    out->set_label(s.label);
    out->set_similarity(s.similarity);
  }
  SetProvenance(*result, response);
  return grpc::Status::OK;
}

}  // namespace losae::reasoning

namespace losae::reasoning {

grpc::Status ReasoningServiceImpl::ResolveLabel(grpc::ServerContext* context,
                                                const v1::ResolveLabelRequest* request,
                                                v1::ResolveLabelResponse* response) {
  if (grpc::Status admitted = runtime::Admit(gate_, *context); !admitted.ok()) return admitted;
  absl::StatusOr<int> suggestions = SuggestionCount(request->max_suggestions());
  if (!suggestions.ok()) return runtime::ToGrpcStatus(suggestions.status());
  absl::StatusOr<LabelResolution> resolution = scorers_.resolver().Resolve(
      request->text(), Labels(request->known_labels()), static_cast<size_t>(*suggestions));
  if (!resolution.ok()) return runtime::ToGrpcStatus(resolution.status());
  response->set_resolved_label(resolution->resolved);
  switch (resolution->match) {
    case LabelMatch::kExact:
      response->set_match(v1::LABEL_MATCH_EXACT);
      break;
    case LabelMatch::kNormalized:
      response->set_match(v1::LABEL_MATCH_NORMALIZED);
      break;
    case LabelMatch::kSynonym:
      response->set_match(v1::LABEL_MATCH_SYNONYM);
      break;
    case LabelMatch::kNone:
      response->set_match(v1::LABEL_MATCH_UNSPECIFIED);
      break;
  }
  for (const std::string& s : resolution->suggestions) response->add_suggestions(s);
  return grpc::Status::OK;
}

}  // namespace losae::reasoning
