// The real losae-reasoning against losae-fake-llm: the LLM path with its faults, the cache across
// restarts, the fallback, bad input, and the API key kept out of logs, metrics and errors.
#include <cmath>
#include <string>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "gmock/gmock.h"
#include "grpcpp/client_context.h"
#include "grpcpp/create_channel.h"
#include "grpcpp/security/credentials.h"
#include "gtest/gtest.h"
#include "losae/v1/reasoning.grpc.pb.h"
#include "nlohmann/json.hpp"
#include "tests/testing/http_get.h"
#include "tests/testing/subprocess.h"
#include "tests/testing/timing.h"

namespace losae {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

constexpr char kApiKey[] = "sk-test-DO-NOT-LEAK-4f1c9a";

class ReasoningServiceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    absl::StatusOr<testing::ChildProcess> fake =
        testing::ChildProcess::Start({LOSAE_FAKE_LLM, "--port=0"});
    ASSERT_TRUE(fake.ok());
    absl::StatusOr<std::string> line = fake->WaitForLine(
        [](const std::string& l) { return l.find("\"listening\"") != std::string::npos; },
        absl::Seconds(20));
    ASSERT_TRUE(line.ok()) << line.status();
    fake_port_ = static_cast<int>(*testing::JsonLogInt(*line, "port"));
    fake_.emplace(*std::move(fake));
    cache_path_ =
        absl::StrCat(::testing::TempDir(), "/reasoning_cache_",
                     ::testing::UnitTest::GetInstance()->current_test_info()->name(), ".sqlite");
    std::remove(cache_path_.c_str());
    StartReasoning(absl::StrCat("http://127.0.0.1:", fake_port_, "/v1"));
  }

  void StartReasoning(const std::string& base_url, std::vector<std::string> extra = {}) {
    reasoning_.reset();
    std::vector<std::string> args = {"--llm_base_url=" + base_url, "--cache_path=" + cache_path_,
                                     "--llm_request_timeout=1s", "--llm_max_attempts=3",
                                     "--llm_breaker_failures=1000"};
    args.insert(args.end(), extra.begin(), extra.end());
    // The key reaches the service the way operators pass it: in the environment.
    setenv("OPENAI_API_KEY", kApiKey, 1);
    absl::StatusOr<testing::RunningService> started = testing::StartService(LOSAE_REASONING, args);
    unsetenv("OPENAI_API_KEY");
    ASSERT_TRUE(started.ok()) << started.status();
    reasoning_.emplace(*std::move(started));
    stub_ = v1::ReasoningService::NewStub(
        grpc::CreateChannel(reasoning_->address(), grpc::InsecureChannelCredentials()));
  }

  void Control(const std::string& json) {
    ASSERT_TRUE(
        testing::HttpPost(absl::StrCat("http://127.0.0.1:", fake_port_, "/control"), json).ok());
  }
  long ChatRequests() {
    absl::StatusOr<std::string> stats =
        testing::HttpGet(absl::StrCat("http://127.0.0.1:", fake_port_, "/stats"));
    return stats.ok() ? nlohmann::json::parse(*stats)["chat_requests"].get<long>() : -1;
  }

  grpc::Status Score(const std::string& target, const std::vector<std::string>& seen,
                     v1::ScoreObjectsResponse* response,
                     absl::Duration deadline = absl::Seconds(20), const std::string& backend = "") {
    v1::ScoreObjectsRequest request;
    request.set_target_label(target);
    for (const std::string& s : seen) request.add_seen_labels(s);
    request.set_backend(backend);
    grpc::ClientContext context;
    context.set_deadline(absl::ToChronoTime(absl::Now() + deadline));
    return stub_->ScoreObjects(&context, request, response);
  }

  std::optional<testing::ChildProcess> fake_;
  int fake_port_ = 0;
  std::string cache_path_;
  std::optional<testing::RunningService> reasoning_;
  std::unique_ptr<v1::ReasoningService::Stub> stub_;
};

TEST_F(ReasoningServiceTest, ScoresWithTheLlmAndCachesAcrossRestarts) {
  // The paper's prompts: one request per distinct label.
  StartReasoning(absl::StrCat("http://127.0.0.1:", fake_port_, "/v1"),
                 {"--llm_prompt_mode=per_object"});
  v1::ScoreObjectsResponse response;
  ASSERT_TRUE(Score("nails", {"hammer", "water tap", "shovel", "hammer"}, &response).ok());
  EXPECT_EQ(response.backend_used(), "openai");
  EXPECT_FALSE(response.degraded());
  ASSERT_EQ(response.scores_size(), 3);  // the duplicate is scored once
  double total = 0;
  for (const v1::ScoredObject& s : response.scores()) {
    total += s.probability();
    EXPECT_LT(s.mean_logprob(), 0);
    EXPECT_EQ(s.answer(), s.label());
    EXPECT_FALSE(s.cached());
    EXPECT_TRUE(s.error().empty());
  }
  EXPECT_NEAR(total, 1.0, 1e-9);
  EXPECT_EQ(ChatRequests(), 3);

  v1::ScoreObjectsResponse again;
  ASSERT_TRUE(Score("nails", {"hammer", "water tap", "shovel"}, &again).ok());
  for (const v1::ScoredObject& s : again.scores()) EXPECT_TRUE(s.cached());
  EXPECT_EQ(ChatRequests(), 3);

  StartReasoning(absl::StrCat("http://127.0.0.1:", fake_port_, "/v1"),
                 {"--llm_prompt_mode=per_object"});
  v1::ScoreObjectsResponse after_restart;
  ASSERT_TRUE(Score("nails", {"hammer", "water tap", "shovel"}, &after_restart).ok());
  EXPECT_EQ(ChatRequests(), 3);
  EXPECT_TRUE(after_restart.scores(0).cached());
  EXPECT_DOUBLE_EQ(after_restart.scores(0).probability(), response.scores(0).probability());

  // The cache backend replays without any network.
  v1::ScoreObjectsResponse replay;
  ASSERT_TRUE(Score("nails", {"hammer", "shovel"}, &replay, absl::Seconds(5), "cache").ok());
  EXPECT_EQ(replay.backend_used(), "cache");
}

TEST_F(ReasoningServiceTest, ChoiceModeAsksOnceForAFewLabelsAndTwiceForThirty) {
  std::vector<std::string> thirty = {
      "hammer",       "water tap",   "shovel",     "harvest bin",   "garden hose",
      "toolbox",      "wheelbarrow", "seed tray",  "ladder",        "feed bag",
      "sink",         "tractor",     "paint can",  "hay bale",      "egg basket",
      "pitchfork",    "rake",        "fuel can",   "scale",         "workbench",
      "compost bin",  "water pump",  "wash tub",   "chicken coop",  "apple tree",
      "watering can", "farm cart",   "tool table", "potting bench", "cardboard box"};
  v1::ScoreObjectsResponse few, many, again;
  ASSERT_TRUE(Score("nails", {"hammer", "water tap", "shovel"}, &few).ok());
  EXPECT_EQ(ChatRequests(), 1);
  EXPECT_FALSE(few.degraded()) << few.degraded_reason();
  ASSERT_EQ(few.scores_size(), 3);
  EXPECT_GT(few.scores(0).probability(), few.scores(1).probability());  // hammer over water tap
  EXPECT_EQ(few.scores(0).answer(), "hammer");  // the option the model named
  ASSERT_TRUE(Score("nails", thirty, &many).ok());
  EXPECT_EQ(ChatRequests(), 1 + 2);  // 19 options, then 11 more with the anchor
  EXPECT_FALSE(many.degraded()) << many.degraded_reason();
  double total = 0, best = 0;
  std::string best_label;
  for (const v1::ScoredObject& s : many.scores()) {
    total += s.probability();
    EXPECT_GT(s.probability(), 0) << s.label();
    if (s.probability() > best) best = s.probability(), best_label = s.label();
  }
  EXPECT_NEAR(total, 1.0, 1e-9);
  EXPECT_EQ(best_label, "hammer");
  // Cached as a whole answer: the same set costs nothing, a different set asks again.
  ASSERT_TRUE(Score("nails", thirty, &again).ok());
  EXPECT_EQ(ChatRequests(), 3);
  for (const v1::ScoredObject& s : again.scores()) EXPECT_TRUE(s.cached());
  ASSERT_TRUE(Score("nails", {"hammer", "water tap"}, &again).ok());
  EXPECT_EQ(ChatRequests(), 4);
}

TEST_F(ReasoningServiceTest, ARefusalIsNeitherAgreementNorAnOption) {
  // Choice mode: an answer that is no option number fails that request (the offline scorer
  // answers, degraded).
  Control(R"({"fault": "refuse", "fault_count": 1})");
  v1::ScoreObjectsResponse choice;
  ASSERT_TRUE(Score("nails", {"hammer", "water tap"}, &choice).ok());
  EXPECT_TRUE(choice.degraded());
  EXPECT_THAT(choice.degraded_reason(), HasSubstr("is not an option number"));
  // Per object: a confident refusal scores as confidence that the object is not the place.
  StartReasoning(absl::StrCat("http://127.0.0.1:", fake_port_, "/v1"),
                 {"--llm_prompt_mode=per_object", "--llm_max_in_flight=1"});
  v1::ScoreObjectsResponse answered;
  ASSERT_TRUE(Score("nails", {"hammer", "water tap"}, &answered).ok());
  EXPECT_GT(answered.scores(0).probability(), 0.7);  // "hammer", confidently
  Control(R"({"fault": "refuse", "fault_count": 1})");
  v1::ScoreObjectsResponse per_object;
  ASSERT_TRUE(Score("box of nails", {"hammer", "water tap"}, &per_object).ok());
  // The first label asked (hammer, with one request in flight) was refused: scored as agreement it
  // would be as confident as above; as a refusal it falls below the water tap.
  EXPECT_EQ(per_object.scores(0).answer(), "I cannot determine that.");
  EXPECT_LT(per_object.scores(0).probability(), per_object.scores(1).probability());
}

TEST_F(ReasoningServiceTest, A429IsRetriedAfterItsRetryAfter) {
  Control(R"({"fault": "429", "fault_count": 1, "retry_after": "1"})");
  const absl::Time start = absl::Now();
  v1::ScoreObjectsResponse response;
  ASSERT_TRUE(Score("sprinkler", {"garden hose"}, &response).ok());
  EXPECT_GE(absl::Now() - start, absl::Seconds(1));
  EXPECT_FALSE(response.degraded());
  EXPECT_TRUE(response.scores(0).error().empty());
  EXPECT_EQ(ChatRequests(), 2);
}

TEST_F(ReasoningServiceTest, A401IsNotRetriedAndTheKeyIsNotRepeated) {
  Control(R"({"fault": "401"})");
  v1::ScoreObjectsResponse response;
  ASSERT_TRUE(Score("trowel", {"hand rake"}, &response).ok());
  EXPECT_EQ(ChatRequests(), 1);
  EXPECT_TRUE(response.degraded());
  EXPECT_EQ(response.backend_used(), "offline");
  EXPECT_THAT(response.degraded_reason(), HasSubstr("HTTP 401"));
  EXPECT_THAT(response.degraded_reason(), HasSubstr("[redacted]"));
  EXPECT_THAT(response.degraded_reason(), Not(HasSubstr(kApiKey)));

  // Nowhere else either: not in the logs, not in the metrics.
  absl::StatusOr<std::string> metrics =
      testing::HttpGet(absl::StrCat("http://127.0.0.1:", reasoning_->metrics_port, "/metrics"));
  ASSERT_TRUE(metrics.ok());
  EXPECT_THAT(*metrics, Not(HasSubstr(kApiKey)));
  EXPECT_THAT(*metrics, HasSubstr("losae_llm_requests_total{outcome=\"http_4xx\"} 1"));
  EXPECT_THAT(*metrics, HasSubstr("losae_reasoning_degraded_total 1"));
  EXPECT_THAT(reasoning_->process.Output(), Not(HasSubstr(kApiKey)));
  EXPECT_THAT(reasoning_->process.Output(), HasSubstr("\"api_key_set\":true"));
}

TEST_F(ReasoningServiceTest, AHangEndsWithinTheDeadline) {
  Control(R"({"fault": "hang", "hang_ms": 30000})");
  const absl::Time start = absl::Now();
  v1::ScoreObjectsResponse response;
  grpc::Status status = Score("bucket", {"wash tub", "water tap"}, &response, absl::Seconds(4));
  const absl::Duration took = absl::Now() - start;
  EXPECT_TRUE(status.ok()) << status.error_message();
  EXPECT_LT(took, testing::Bound(absl::Seconds(4)));
  EXPECT_TRUE(response.degraded());  // every attempt timed out; the offline scorer answered
  EXPECT_THAT(response.degraded_reason(), HasSubstr("did not answer in time"));
}

// The paper's per-object prompts, every request hanging: the LLM gets part of the caller's
// deadline and the offline answer the rest, so the caller gets the degraded answer the README
// promises, not DEADLINE_EXCEEDED.
TEST_F(ReasoningServiceTest, PerObjectScoringThatHangsDegradesWithinTheDeadline) {
  StartReasoning(absl::StrCat("http://127.0.0.1:", fake_port_, "/v1"),
                 {"--llm_prompt_mode=per_object"});
  Control(R"({"fault": "hang", "hang_ms": 30000})");
  const absl::Time start = absl::Now();
  v1::ScoreObjectsResponse response;
  grpc::Status status =
      Score("bucket", {"wash tub", "water tap", "hammer", "feed bag"}, &response, absl::Seconds(4));
  const absl::Duration took = absl::Now() - start;
  ASSERT_TRUE(status.ok()) << status.error_message();
  EXPECT_LT(took, absl::Seconds(4));
  EXPECT_TRUE(response.degraded());
  EXPECT_EQ(response.backend_used(), "offline");
  EXPECT_EQ(response.scores_size(), 4);
}

TEST_F(ReasoningServiceTest, TruncatedJsonAndMissingLogprobsArePerLabelErrors) {
  StartReasoning(absl::StrCat("http://127.0.0.1:", fake_port_, "/v1"),
                 {"--llm_prompt_mode=per_object"});
  for (const char* fault : {"truncated", "no_logprobs", "empty_logprobs"}) {
    Control(absl::StrCat(R"({"fault": ")", fault, R"(", "fault_count": 1})"));
    v1::ScoreObjectsResponse response;
    // One label, so the faulty answer is the only one: it must be an error, not a crash.
    ASSERT_TRUE(Score(absl::StrCat("scrub brush ", fault), {"wash tub"}, &response).ok());
    EXPECT_TRUE(response.degraded()) << fault;
    EXPECT_THAT(response.degraded_reason(),
                HasSubstr(std::string(fault) == "truncated" ? "malformed JSON" : "logprobs"));
  }
  Control(R"({"fault": "no_logprobs", "fault_count": 1})");
  v1::ScoreObjectsResponse mixed;
  ASSERT_TRUE(Score("harvest knife", {"harvest bin", "scale"}, &mixed).ok());
  // No silent zero: the failed label takes the offline scorer's probability, and says so.
  EXPECT_TRUE(mixed.degraded());
  EXPECT_THAT(mixed.degraded_reason(), HasSubstr("failed for 1 of 2 labels"));
  EXPECT_THAT(mixed.degraded_reason(), HasSubstr("offline scorer's"));
  int errors = 0;
  double total = 0;
  for (const v1::ScoredObject& s : mixed.scores()) {
    total += s.probability();
    EXPECT_GT(s.probability(), 0) << s.label();
    if (!s.error().empty()) {
      ++errors;
      EXPECT_THAT(s.error(), HasSubstr("no logprobs"));
      EXPECT_THAT(mixed.degraded_reason(), HasSubstr(s.label()));
    }
  }
  EXPECT_NEAR(total, 1.0, 1e-9);
  EXPECT_EQ(errors, 1);
}

TEST_F(ReasoningServiceTest, AnEndpointThatIsDownGivesADegradedOfflineAnswer) {
  StartReasoning("http://127.0.0.1:1/v1");
  v1::ScoreObjectsResponse response;
  const absl::Time start = absl::Now();
  ASSERT_TRUE(Score("hoe", {"shovel", "wash tub"}, &response, absl::Seconds(10)).ok());
  EXPECT_LT(absl::Now() - start, testing::Bound(absl::Seconds(10)));
  EXPECT_TRUE(response.degraded());
  EXPECT_EQ(response.backend_used(), "offline");
  EXPECT_NEAR(response.scores(0).probability() + response.scores(1).probability(), 1.0, 1e-9);

  StartReasoning("http://127.0.0.1:1/v1", {"--on_llm_failure=fail"});
  grpc::Status strict = Score("hoe", {"shovel"}, &response, absl::Seconds(10));
  EXPECT_EQ(strict.error_code(), grpc::StatusCode::UNAVAILABLE);
}

TEST_F(ReasoningServiceTest, BadInputIsRejected) {
  v1::ScoreObjectsResponse response;
  auto expect = [&](const std::string& target, const std::vector<std::string>& seen,
                    const std::string& message, const std::string& backend = "") {
    grpc::Status status = Score(target, seen, &response, absl::Seconds(5), backend);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << message;
    EXPECT_THAT(status.error_message(), HasSubstr(message));
  };
  expect("", {"hammer"}, "target_label: empty label");
  expect("drill", {}, "seen_labels: empty list");
  expect("drill", {std::string(201, 'a')}, "longer than 200");
  expect("drill", {"tab\there"}, "control character");
  expect("drill", std::vector<std::string>(1001, "x"), "at most 1000");
  expect("drill", {"hammer"}, "unknown backend \"gpt9\"", "gpt9");
  EXPECT_EQ(ChatRequests(), 0);
}

TEST_F(ReasoningServiceTest, PlacesReachTheOfflineScorerAndAreValidated) {
  auto score = [&](std::vector<std::vector<std::string>> places, v1::ScoreObjectsResponse* out) {
    v1::ScoreObjectsRequest request;
    request.set_target_label("nails");
    for (const char* l : {"hammer", "vise", "water tap", "garden hose"}) request.add_seen_labels(l);
    request.set_backend("offline");
    for (const auto& place : places) {
      v1::LabelGroup* group = request.add_places();
      for (const std::string& l : place) group->add_labels(l);
    }
    grpc::ClientContext context;
    context.set_deadline(absl::ToChronoTime(absl::Now() + absl::Seconds(10)));
    return stub_->ScoreObjects(&context, request, out);
  };
  v1::ScoreObjectsResponse alone, placed, bad;
  ASSERT_TRUE(score({}, &alone).ok());
  ASSERT_TRUE(score({{"hammer", "vise"}, {"water tap", "garden hose"}}, &placed).ok());
  // seen_labels order: hammer, vise, water tap, garden hose.
  EXPECT_GT(placed.scores(1).probability() / placed.scores(2).probability(),
            alone.scores(1).probability() / alone.scores(2).probability());
  grpc::Status status = score({{"hammer", "tab\there"}}, &bad);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(status.error_message(), HasSubstr("places[0].labels[1]"));
  status = score(std::vector<std::vector<std::string>>(1001, {"hammer"}), &bad);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(status.error_message(), HasSubstr("at most 1000"));
}

TEST_F(ReasoningServiceTest, ResolveLabelMatchesSynonymsAndSuggests) {
  auto resolve = [&](const std::string& text, int max, v1::ResolveLabelResponse* out) {
    v1::ResolveLabelRequest request;
    request.set_text(text);
    for (const char* l : {"wrench", "hammer", "watering can"}) request.add_known_labels(l);
    request.set_max_suggestions(max);
    grpc::ClientContext context;
    context.set_deadline(absl::ToChronoTime(absl::Now() + absl::Seconds(10)));
    return stub_->ResolveLabel(&context, request, out);
  };
  v1::ResolveLabelResponse spanner, unknown, bad;
  ASSERT_TRUE(resolve("Spanner", 0, &spanner).ok());
  EXPECT_EQ(spanner.resolved_label(), "wrench");
  EXPECT_EQ(spanner.match(), v1::LABEL_MATCH_SYNONYM);
  EXPECT_EQ(spanner.suggestions_size(), 2);  // the other two
  ASSERT_TRUE(resolve("unobtainium", 1, &unknown).ok());
  EXPECT_TRUE(unknown.resolved_label().empty());
  EXPECT_EQ(unknown.match(), v1::LABEL_MATCH_UNSPECIFIED);
  EXPECT_EQ(unknown.suggestions_size(), 1);
  grpc::Status status = resolve("wrench", 21, &bad);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(status.error_message(), HasSubstr("max_suggestions"));
  EXPECT_EQ(ChatRequests(), 0);  // resolution never asks the LLM
}

TEST_F(ReasoningServiceTest, RoomsAndSimilarityAnswer) {
  v1::ScoreRoomsRequest rooms;
  rooms.set_target_label("screwdriver");
  rooms.add_room_names("tool storage");
  rooms.add_room_names("wash station");
  v1::ScoreRoomsResponse room_scores;
  grpc::ClientContext context;
  context.set_deadline(absl::ToChronoTime(absl::Now() + absl::Seconds(10)));
  ASSERT_TRUE(stub_->ScoreRooms(&context, rooms, &room_scores).ok());
  ASSERT_EQ(room_scores.scores_size(), 2);
  EXPECT_NEAR(room_scores.scores(0).probability() + room_scores.scores(1).probability(), 1, 1e-9);
  EXPECT_FALSE(room_scores.scores(0).answer().empty());  // the number the model stated

  v1::SimilarityRequest similarity;
  similarity.set_target_label("drill");
  similarity.add_labels("screwdriver");
  v1::SimilarityResponse similar;
  grpc::ClientContext context2;
  context2.set_deadline(absl::ToChronoTime(absl::Now() + absl::Seconds(10)));
  ASSERT_TRUE(stub_->Similarity(&context2, similarity, &similar).ok());
  EXPECT_EQ(similar.backend_used(), "offline");  // no embeddings model configured: GloVe
  EXPECT_FALSE(similar.degraded());
}

TEST_F(ReasoningServiceTest, SimilarityUsesTheEmbeddingsEndpointWhenConfigured) {
  StartReasoning(absl::StrCat("http://127.0.0.1:", fake_port_, "/v1"),
                 {"--llm_embeddings_model=fake-embedding"});
  v1::SimilarityRequest request;
  request.set_target_label("drill");
  request.add_labels("screwdriver");
  request.add_labels("colander");
  v1::SimilarityResponse response;
  grpc::ClientContext context;
  context.set_deadline(absl::ToChronoTime(absl::Now() + absl::Seconds(10)));
  ASSERT_TRUE(stub_->Similarity(&context, request, &response).ok());
  EXPECT_EQ(response.backend_used(), "openai");
  EXPECT_EQ(response.model(), "fake-embedding");
  ASSERT_EQ(response.similarities_size(), 2);
  EXPECT_GT(response.similarities(0).similarity(), response.similarities(1).similarity());

  Control(R"({"fault": "500"})");
  v1::SimilarityResponse degraded;
  grpc::ClientContext context2;
  context2.set_deadline(absl::ToChronoTime(absl::Now() + absl::Seconds(10)));
  ASSERT_TRUE(stub_->Similarity(&context2, request, &degraded).ok());
  EXPECT_TRUE(degraded.degraded());
  EXPECT_EQ(degraded.backend_used(), "offline");
}

}  // namespace
}  // namespace losae
