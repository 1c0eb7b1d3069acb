#include "services/reasoning/core/scorer_factory.h"

#include <cstdlib>
#include <fstream>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/strip.h"
#include "services/reasoning/core/fallback_scorer.h"
#include "services/reasoning/core/offline_scorer.h"
#include "services/reasoning/core/score_cache.h"

namespace losae::reasoning {
namespace {

constexpr const char* kBackends[] = {"offline", "openai", "cache"};

}  // namespace

absl::Status ReasoningConfig::Validate() const {
  if (!backend.empty() && backend != "offline" && backend != "openai" && backend != "cache") {
    return absl::InvalidArgumentError(
        absl::StrCat("unknown backend \"", backend, "\" (expected offline, openai or cache)"));
  }
  if (on_llm_failure != "fallback" && on_llm_failure != "fail") {
    return absl::InvalidArgumentError("on_llm_failure must be fallback or fail");
  }
  if (default_deadline <= absl::ZeroDuration()) {
    return absl::InvalidArgumentError("default_deadline must be positive");
  }
  if (llm_configured()) {
    OpenAiConfig effective = openai;
    if (effective.base_url.empty()) effective.base_url = "https://api.openai.com/v1";
    if (absl::Status status = effective.Validate(); !status.ok()) return status;
  }
  if (backend == "cache" && cache_path.empty()) {
    return absl::InvalidArgumentError("backend \"cache\" needs --cache_path");
  }
  return retry.Validate();
}

absl::StatusOr<std::string> LoadApiKey(const std::string& key_file) {
  if (!key_file.empty()) {
    std::ifstream in(key_file);
    if (!in) return absl::NotFoundError(absl::StrCat("cannot read the API key file ", key_file));
    std::string line;
    std::getline(in, line);
    return std::string(absl::StripAsciiWhitespace(line));
  }
  const char* env = std::getenv("OPENAI_API_KEY");
  return std::string(env == nullptr ? "" : absl::StripAsciiWhitespace(env));
}

absl::StatusOr<Scorer*> ScorerSet::Get(absl::string_view name) const {
  if (name.empty()) name = default_;
  auto it = scorers_.find(name);
  if (it != scorers_.end()) return it->second.get();
  for (const char* known : kBackends) {
    if (name == known) {
      return absl::FailedPreconditionError(absl::StrCat(
          "backend \"", name, "\" is not configured here",
          name == "cache" ? " (start the service with --cache_path)"
                          : " (start the service with --llm_base_url or OPENAI_API_KEY)"));
    }
  }
  return absl::InvalidArgumentError(absl::StrCat("unknown backend \"", name, "\" (expected one of ",
                                                 absl::StrJoin(names(), ", "), ")"));
}

std::vector<std::string> ScorerSet::names() const {
  std::vector<std::string> out;
  for (const auto& [name, scorer] : scorers_) out.push_back(name);
  return out;
}

absl::StatusOr<ScorerSet> BuildScorers(const ReasoningConfig& config, LlmObserver* observer,
                                       std::shared_ptr<HttpTransport> transport) {
  if (absl::Status status = config.Validate(); !status.ok()) return status;
  ScorerSet set;
  absl::StatusOr<std::unique_ptr<OfflineScorer>> offline = OfflineScorer::Load(
      config.embeddings_path.empty() ? DefaultEmbeddingsPath() : config.embeddings_path,
      config.wordnet_dir);
  if (!offline.ok()) return offline.status();
  std::shared_ptr<OfflineScorer> offline_scorer(*std::move(offline));
  set.scorers_["offline"] = offline_scorer;
  set.resolver_ = std::make_shared<LabelResolver>(offline_scorer->wordnet(), offline_scorer);

  std::shared_ptr<ScoreCache> cache;
  if (!config.cache_path.empty()) {
    absl::StatusOr<std::unique_ptr<ScoreCache>> opened = ScoreCache::Open(config.cache_path);
    if (!opened.ok()) return opened.status();
    cache = *std::move(opened);
  }
  OpenAiConfig openai = config.openai;
  if (openai.base_url.empty()) openai.base_url = "https://api.openai.com/v1";
  auto make_openai = [&] {
    std::shared_ptr<HttpTransport> base = transport ? transport : MakeCurlTransport();
    auto retrying = std::make_shared<RetryingTransport>(base, config.retry, observer);
    auto breaker = std::make_shared<CircuitBreakerTransport>(retrying, config.breaker, observer);
    return std::make_shared<OpenAiScorer>(openai, breaker, observer);
  };
  const OnLlmFailure mode =
      config.on_llm_failure == "fail" ? OnLlmFailure::kFail : OnLlmFailure::kFallback;
  if (config.llm_configured()) {
    std::shared_ptr<OpenAiScorer> llm = make_openai();
    std::shared_ptr<Scorer> primary = llm;
    if (cache) {
      primary = std::make_shared<CachingScorer>(llm, cache, openai.TemplateHash(), false, observer);
    }
    set.scorers_["openai"] =
        std::make_shared<FallbackScorer>(primary, offline_scorer, mode, observer);
  }
  if (cache) {
    // Replays what the LLM answered before, without a network; misses are per-label errors.
    std::shared_ptr<OpenAiScorer> recorded = make_openai();
    set.scorers_["cache"] =
        std::make_shared<CachingScorer>(recorded, cache, openai.TemplateHash(), true, observer);
  }
  set.default_ = !config.backend.empty()   ? config.backend
                 : config.llm_configured() ? "openai"
                                           : "offline";
  if (set.scorers_.count(set.default_) == 0) {
    return absl::FailedPreconditionError(
        absl::StrCat("default backend \"", set.default_, "\" is not configured"));
  }
  return set;
}

}  // namespace losae::reasoning
