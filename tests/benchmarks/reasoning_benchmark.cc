// Reasoning benchmark (tools/bench.sh reasoning): one ScoreObjects call of 30 distinct labels
// against losae-fake-llm with 200 ms latency (concurrent vs the paper's sequential loop), a warm
// cache call, the offline scorer's load and scoring time, and its ranking on the worlds' trials.
#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "common/world/world.h"
#include "nlohmann/json.hpp"
#include "services/reasoning/core/offline_scorer.h"
#include "services/reasoning/core/openai_scorer.h"
#include "services/reasoning/core/retry.h"
#include "services/reasoning/core/score_cache.h"
#include "services/reasoning/tools/dev_set.h"
#include "tests/testing/http_get.h"
#include "tests/testing/subprocess.h"

namespace losae::reasoning {
namespace {

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

std::vector<std::string> ThirtyLabels() {
  absl::StatusOr<world::World> campus =
      world::LoadWorldFile(std::string(LOSAE_SOURCE_DIR) + "/tools/worlds/campus_farm.json");
  std::set<std::string> labels;
  for (const world::Object& o : campus->objects) labels.insert(o.label);
  std::vector<std::string> out(labels.begin(), labels.end());
  out.resize(30);
  return out;
}

void LlmFigures() {
  absl::StatusOr<testing::ChildProcess> fake =
      testing::ChildProcess::Start({LOSAE_FAKE_LLM, "--port=0", "--latency_ms=200"});
  absl::StatusOr<std::string> line = fake->WaitForLine(
      [](const std::string& l) { return l.find("\"listening\"") != std::string::npos; },
      absl::Seconds(20));
  if (!line.ok()) {
    std::printf("fake LLM did not start: %s\n", std::string(line.status().message()).c_str());
    return;
  }
  const long port = *testing::JsonLogInt(*line, "port");
  const std::vector<std::string> labels = ThirtyLabels();
  std::printf("== LLM path against losae-fake-llm (200 ms per request), %zu distinct labels\n",
              labels.size());
  for (int in_flight : {1, 16, 32}) {
    OpenAiConfig config;
    config.base_url = absl::StrCat("http://127.0.0.1:", port, "/v1");
    config.max_in_flight = in_flight;
    auto transport = std::make_shared<RetryingTransport>(MakeCurlTransport(), RetryPolicy{});
    OpenAiScorer scorer(config, transport);
    // One request alone, for the single-request latency.
    const auto single_start = std::chrono::steady_clock::now();
    (void)scorer.ScoreObjects("drill", {labels[0]}, absl::Now() + absl::Seconds(30));
    const double single = Seconds(single_start);
    const auto start = std::chrono::steady_clock::now();
    absl::StatusOr<ScoreResult> result =
        scorer.ScoreObjects("drill", labels, absl::Now() + absl::Seconds(60));
    const double wall = Seconds(start);
    int errors = 0;
    if (result.ok()) {
      for (const LabelScore& s : result->scores) errors += !s.error.empty();
    }
    std::printf(
        "  max_in_flight %2d: one call %7.1f ms = %5.2f x a single request (%.1f ms); "
        "the sequential loop would take %.0f ms; errors %d\n",
        in_flight, wall * 1e3, wall / single, single * 1e3, single * 1e3 * labels.size(),
        result.ok() ? errors : -1);
  }
  // Warm cache.
  OpenAiConfig config;
  config.base_url = absl::StrCat("http://127.0.0.1:", port, "/v1");
  const std::string cache_path = "/tmp/losae-bench-cache.sqlite";
  std::remove(cache_path.c_str());
  auto llm = std::make_shared<OpenAiScorer>(
      config, std::make_shared<RetryingTransport>(MakeCurlTransport(), RetryPolicy{}));
  CachingScorer cached(llm, *ScoreCache::Open(cache_path), config.TemplateHash(), false);
  (void)cached.ScoreObjects("drill", labels, absl::Now() + absl::Seconds(60));
  std::vector<double> warm;
  for (int i = 0; i < 20; ++i) {
    const auto start = std::chrono::steady_clock::now();
    (void)cached.ScoreObjects("drill", labels, absl::Now() + absl::Seconds(60));
    warm.push_back(Seconds(start));
  }
  std::sort(warm.begin(), warm.end());
  std::printf("  warm cache, 30 labels: median %.2f ms, max %.2f ms\n", warm[10] * 1e3,
              warm.back() * 1e3);
}

// Nouns spread through WordNet's index, as labels: a memory far larger than a farm's, up to the
// request limit. Its pair relatedness (the hubness correction) is what grows with n².
std::vector<std::string> WordNetNouns(const WordNet& wordnet, size_t count) {
  std::vector<std::string> lemmas;
  for (std::string& lemma : wordnet.Lemmas()) {
    if (!std::isalpha(static_cast<unsigned char>(lemma[0]))) continue;  // "'hood", "1000"
    std::replace(lemma.begin(), lemma.end(), '_', ' ');
    lemmas.push_back(std::move(lemma));
  }
  std::vector<std::string> nouns;
  if (lemmas.empty()) return nouns;
  const size_t stride = std::max<size_t>(1, lemmas.size() / count);
  for (size_t i = 0; i < lemmas.size() && nouns.size() < count; i += stride) {
    nouns.push_back(lemmas[i]);
  }
  return nouns;
}

void LargeMemoryFigures(OfflineScorer& scorer, const std::vector<std::string>& targets) {
  if (scorer.wordnet() == nullptr) return;
  for (size_t n : {100, 300, 1000}) {
    const std::vector<std::string> labels = WordNetNouns(*scorer.wordnet(), n);
    if (labels.size() < n || targets.size() < 2) return;
    // A failed call would time nothing: say so instead of printing its time.
    auto timed = [&](const std::string& target, double* seconds) {
      const auto start = std::chrono::steady_clock::now();
      const absl::StatusOr<ScoreResult> result =
          scorer.ScoreObjects(target, labels, absl::InfiniteFuture());
      *seconds = Seconds(start);
      if (!result.ok()) {
        std::printf("  %zu WordNet nouns, target %s: %s\n", n, target.c_str(),
                    std::string(result.status().message()).c_str());
      }
      return result.ok();
    };
    double first = 0;
    if (!timed(targets[0], &first)) return;
    std::vector<double> again;
    for (size_t t = 1; t < targets.size() && t <= 10; ++t) {
      double seconds = 0;
      if (!timed(targets[t], &seconds)) return;
      again.push_back(seconds);
    }
    std::sort(again.begin(), again.end());
    std::printf("  %zu WordNet nouns: a new memory %.1f ms; %zu new targets on it: median %.1f ms\n",
                n, first * 1e3, again.size(), again[again.size() / 2] * 1e3);
  }
}

void OfflineFigures() {
  std::printf("== offline scorer\n");
  const auto load_start = std::chrono::steady_clock::now();
  auto scorer = OfflineScorer::Load(DefaultEmbeddingsPath(), "/usr/share/wordnet");
  const double load = Seconds(load_start);
  if (!scorer.ok()) {
    std::printf("  cannot load: %s\n", std::string(scorer.status().message()).c_str());
    return;
  }
  std::printf("  load (memory-mapped vectors + WordNet index): %.0f ms\n", load * 1e3);
  const std::vector<std::string> labels = ThirtyLabels();
  std::vector<double> times;
  for (int i = 0; i < 50; ++i) {
    const auto start = std::chrono::steady_clock::now();
    (void)(*scorer)->ScoreObjects(i % 2 ? "drill" : "water hose nozzle", labels,
                                  absl::InfiniteFuture());
    times.push_back(Seconds(start));
  }
  std::sort(times.begin(), times.end());
  std::printf(
      "  30 labels, two targets alternating: median %.2f ms, max %.2f ms (the first call)\n",
      times[25] * 1e3, times.back() * 1e3);
  // A new target each call, as each FindObject brings: nothing of it is memoised yet.
  std::vector<std::string> targets;
  for (const char* world :
       {"/tools/worlds/campus_farm.json", "/tools/worlds/valley_market_garden.json"}) {
    const absl::StatusOr<world::World> farm =
        world::LoadWorldFile(std::string(LOSAE_SOURCE_DIR) + world);
    if (!farm.ok()) continue;
    for (const world::Trial& t : farm->trials) {
      if (std::find(targets.begin(), targets.end(), t.target) == targets.end())
        targets.push_back(t.target);
    }
  }
  std::vector<double> fresh;
  for (const std::string& target : targets) {
    const auto start = std::chrono::steady_clock::now();
    (void)(*scorer)->ScoreObjects(target, labels, absl::InfiniteFuture());
    fresh.push_back(Seconds(start));
  }
  std::sort(fresh.begin(), fresh.end());
  std::printf("  30 labels, %zu distinct new targets: median %.2f ms, p90 %.2f ms, max %.2f ms\n",
              fresh.size(), fresh[fresh.size() / 2] * 1e3, fresh[fresh.size() * 9 / 10] * 1e3,
              fresh.back() * 1e3);
  LargeMemoryFigures(**scorer, targets);
}

// Top-1 / top-3 on the development set (never the trials) for a scorer configuration.
void DevSet(const char* name, OfflineScorerConfig config) {
  absl::StatusOr<std::vector<DevFarm>> dev =
      LoadDevSet(std::string(LOSAE_SOURCE_DIR) + "/services/reasoning/testing/dev_pairs.json");
  auto scorer = OfflineScorer::Load(DefaultEmbeddingsPath(), "/usr/share/wordnet", config);
  if (!dev.ok() || !scorer.ok()) {
    std::printf("  dev set: %s\n",
                std::string((dev.ok() ? scorer.status() : dev.status()).message()).c_str());
    return;
  }
  absl::StatusOr<RankFigures> figures = EvaluateDevSet(**scorer, *dev);
  if (!figures.ok()) return;
  std::printf("  dev set, %-34s top-1 %3d/%d, top-3 %3d/%d\n", name, figures->top1, figures->count,
              figures->top3, figures->count);
}

// Both prompt modes against the fake LLM (whose knowledge is the offline scorer's relatedness),
// on the development set: ranking quality and chat requests per ScoreObjects.
void PromptModes() {
  absl::StatusOr<testing::ChildProcess> fake =
      testing::ChildProcess::Start({LOSAE_FAKE_LLM, "--port=0"});
  absl::StatusOr<std::string> line = fake->WaitForLine(
      [](const std::string& l) { return l.find("\"listening\"") != std::string::npos; },
      absl::Seconds(20));
  absl::StatusOr<std::vector<DevFarm>> dev = LoadDevSet(
      std::string(LOSAE_SOURCE_DIR) + "/services/reasoning/testing/dev_pairs.json");
  if (!line.ok() || !dev.ok()) return;
  const long port = *testing::JsonLogInt(*line, "port");
  const std::string base = absl::StrCat("http://127.0.0.1:", port);
  std::printf("== prompt modes on the development set, against losae-fake-llm\n");
  for (const char* mode : {"choice", "per_object"}) {
    OpenAiConfig config;
    config.base_url = base + "/v1";
    config.prompt_mode = mode;
    config.max_in_flight = 32;
    auto transport = std::make_shared<RetryingTransport>(MakeCurlTransport(), RetryPolicy{});
    OpenAiScorer scorer(config, transport);
    (void)testing::HttpPost(base + "/reset", "{}");
    absl::StatusOr<RankFigures> figures = EvaluateDevSet(scorer, *dev);
    absl::StatusOr<std::string> stats = testing::HttpGet(base + "/stats");
    const long requests =
        stats.ok() ? nlohmann::json::parse(*stats)["chat_requests"].get<long>() : -1;
    if (!figures.ok()) {
      std::printf("  %-10s %s\n", mode, std::string(figures.status().message()).c_str());
      continue;
    }
    std::printf("  %-10s top-1 %3d/%d, top-3 %3d/%d; %.1f chat requests per ScoreObjects (%d labels "
                "on average)\n",
                mode, figures->top1, figures->count, figures->top3, figures->count,
                static_cast<double>(requests) / figures->count, figures->mean_labels);
  }
}

}  // namespace
}  // namespace losae::reasoning

int main() {
  losae::reasoning::LlmFigures();
  losae::reasoning::OfflineFigures();
  std::printf("== offline scorer settings on the development set\n");
  losae::reasoning::DevSet("defaults (losae-tune-offline's)", {});
  losae::reasoning::OfflineScorerConfig before;  // the hand-set weights of stop 8
  before.taxonomy_weight = 0.30;
  before.gloss_weight = 0.15;
  before.lexical_weight = before.same_head_weight = before.definition_weight = 0;
  before.place_weight = before.domain_weight = 0;
  before.hubness_weight = 0.5;
  before.temperature = 0.1;
  losae::reasoning::DevSet("hand-set weights before issue 14", before);
  losae::reasoning::PromptModes();
  return 0;
}
