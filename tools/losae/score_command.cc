// losae score --target drill --seen "hammer,water tap,shovel" [--backend B] [--addr HOST:PORT]
// losae score --world FILE --trials [--addr HOST:PORT] [--backend B]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "absl/time/clock.h"
#include "common/config/flags.h"
#include "common/runtime/channel.h"
#include "common/runtime/grpc_status.h"
#include "common/world/world.h"
#include "grpcpp/channel.h"
#include "grpcpp/client_context.h"
#include "losae/v1/reasoning.grpc.pb.h"
#include "nlohmann/json.hpp"
#include "services/reasoning/core/offline_scorer.h"
#include "services/reasoning/core/request_validation.h"
#include "tools/losae/command.h"

namespace losae::cli {
namespace {

struct Scored {
  std::vector<std::pair<std::string, double>> scores;  // label, probability
  std::string backend;
  bool degraded = false;
  std::string degraded_reason;
};

class ScoreSource {
 public:
  virtual ~ScoreSource() = default;
  // `places`: labels remembered together (may be empty).
  virtual absl::StatusOr<Scored> Score(const std::string& target,
                                       const std::vector<std::string>& seen,
                                       const std::vector<std::vector<std::string>>& places) = 0;
};

class RemoteSource final : public ScoreSource {
 public:
  RemoteSource(const std::string& addr, std::shared_ptr<grpc::Channel> channel, std::string backend,
               absl::Duration timeout)
      : stub_(v1::ReasoningService::NewStub(std::move(channel))),
        addr_(addr),
        backend_(std::move(backend)),
        timeout_(timeout) {}
  absl::StatusOr<Scored> Score(const std::string& target, const std::vector<std::string>& seen,
                               const std::vector<std::vector<std::string>>& places) override {
    v1::ScoreObjectsRequest request;
    request.set_target_label(target);
    for (const std::string& label : seen) request.add_seen_labels(label);
    for (const std::vector<std::string>& place : places) {
      v1::LabelGroup* group = request.add_places();
      for (const std::string& label : place) group->add_labels(label);
    }
    request.set_backend(backend_);
    grpc::ClientContext context;
    context.set_deadline(absl::ToChronoTime(absl::Now() + timeout_));
    v1::ScoreObjectsResponse response;
    grpc::Status status = stub_->ScoreObjects(&context, request, &response);
    if (!status.ok())
      return runtime::FromGrpcStatus(status, absl::StrCat("ScoreObjects at ", addr_));
    Scored out;
    for (const v1::ScoredObject& s : response.scores())
      out.scores.emplace_back(s.label(), s.probability());
    out.backend = response.backend_used();
    out.degraded = response.degraded();
    out.degraded_reason = response.degraded_reason();
    return out;
  }

 private:
  std::unique_ptr<v1::ReasoningService::Stub> stub_;
  std::string addr_;
  std::string backend_;
  absl::Duration timeout_;
};

class OfflineSource final : public ScoreSource {
 public:
  explicit OfflineSource(std::unique_ptr<reasoning::OfflineScorer> scorer)
      : scorer_(std::move(scorer)) {}
  absl::StatusOr<Scored> Score(const std::string& target, const std::vector<std::string>& seen,
                               const std::vector<std::vector<std::string>>& places) override {
    absl::StatusOr<std::vector<std::string>> labels =
        reasoning::ValidateQuery(target, seen, "seen");
    if (!labels.ok()) return labels.status();
    if (absl::Status status = reasoning::ValidatePlaces(places); !status.ok()) return status;
    absl::StatusOr<reasoning::ScoreResult> result =
        scorer_->ScoreObjectsInPlaces(target, *labels, places, absl::InfiniteFuture());
    if (!result.ok()) return result.status();
    Scored out;
    for (const reasoning::LabelScore& s : result->scores)
      out.scores.emplace_back(s.label, s.probability);
    out.backend = result->backend;
    return out;
  }

 private:
  std::unique_ptr<reasoning::OfflineScorer> scorer_;
};

void PrintDistribution(const std::string& target, Scored scored) {
  std::sort(scored.scores.begin(), scored.scores.end(),
            [](const auto& a, const auto& b) { return a.second > b.second; });
  std::printf(
      "p(%s | seen object), backend %s%s\n", target.c_str(), scored.backend.c_str(),
      scored.degraded ? absl::StrCat(" (degraded: ", scored.degraded_reason, ")").c_str() : "");
  size_t width = 0;
  for (const auto& [label, p] : scored.scores) width = std::max(width, label.size());
  for (const auto& [label, p] : scored.scores) {
    std::string bar;
    for (int i = 0; i < static_cast<int>(std::lround(p * 40)); ++i) bar += "\u2588";
    std::printf("  %-*s %6.3f %s\n", static_cast<int>(width), label.c_str(), p, bar.c_str());
  }
}

// The seen object the trial's target was placed next to: the nearest object at its waypoint.
std::string NextTo(const world::World& world, const world::Trial& trial) {
  std::string best;
  double best_distance = INFINITY;
  for (const world::Object& o : world.objects) {
    if (o.waypoint != trial.target_waypoint) continue;
    const double d =
        std::hypot(o.x - trial.target_xyz[0], o.y - trial.target_xyz[1], o.z - trial.target_xyz[2]);
    if (d < best_distance) {
      best_distance = d;
      best = o.label;
    }
  }
  return best;
}

int Trials(ScoreSource& source, const std::string& world_path, bool as_json) {
  absl::StatusOr<world::World> world = world::LoadWorldFile(world_path);
  if (!world.ok()) {
    std::fprintf(stderr, "losae score: %s\n", std::string(world.status().message()).c_str());
    return 1;
  }
  std::set<std::string> distinct;
  for (const world::Object& o : world->objects) distinct.insert(o.label);
  const std::vector<std::string> seen(distinct.begin(), distinct.end());
  const std::vector<std::vector<std::string>> places = world::LabelsByWaypoint(*world);
  int top1 = 0, top3 = 0, counted = 0;
  nlohmann::json rows = nlohmann::json::array();
  if (!as_json) {
    std::printf("%-20s %-18s %5s  %s\n", "target", "placed next to", "rank", "top 3");
  }
  for (const world::Trial& trial : world->trials) {
    const std::string next_to = NextTo(*world, trial);
    absl::StatusOr<Scored> scored = source.Score(trial.target, seen, places);
    if (!scored.ok()) {
      std::fprintf(stderr, "losae score: %s: %s\n", trial.target.c_str(),
                   std::string(scored.status().message()).c_str());
      return 1;
    }
    std::sort(scored->scores.begin(), scored->scores.end(),
              [](const auto& a, const auto& b) { return a.second > b.second; });
    double p_next = 0;
    for (const auto& [label, p] : scored->scores) {
      if (label == next_to) p_next = p;
    }
    int rank = 1;
    for (const auto& [label, p] : scored->scores) rank += p > p_next ? 1 : 0;
    ++counted;
    top1 += rank == 1;
    top3 += rank <= 3;
    std::vector<std::string> first3;
    for (size_t i = 0; i < std::min<size_t>(3, scored->scores.size()); ++i) {
      first3.push_back(scored->scores[i].first);
    }
    rows.push_back(
        {{"target", trial.target}, {"next_to", next_to}, {"rank", rank}, {"top3", first3}});
    if (!as_json) {
      std::printf("%-20s %-18s %5d  %s\n", trial.target.c_str(), next_to.c_str(), rank,
                  absl::StrJoin(first3, ", ").c_str());
    }
  }
  const double n = static_cast<double>(seen.size());
  if (as_json) {
    std::puts(nlohmann::json{{"world", world->name},
                             {"trials", rows},
                             {"labels", seen.size()},
                             {"top1", top1},
                             {"top3", top3},
                             {"count", counted}}
                  .dump(2)
                  .c_str());
  } else {
    std::printf(
        "%s: %zu seen labels; next-to object ranked first in %d/%d trials, in the top 3 "
        "in %d/%d (random: %.1f and %.1f of %d)\n",
        world->name.c_str(), seen.size(), top1, counted, top3, counted, counted / n,
        3 * counted / n, counted);
  }
  return 0;
}

}  // namespace

int RunScoreCommand(const CommandArgs& args) {
  std::string target, seen_list, backend, world_path;
  runtime::ChannelOptions server;
  std::string& addr = server.address;
  std::string embeddings, wordnet_dir = "/usr/share/wordnet";
  bool trials = false, as_json = false;
  absl::Duration timeout = absl::Seconds(60);
  config::FlagSet flags("losae score", "Print p(target | seen object) as a sorted table.");
  flags.AddString("target", &target, "the object to find");
  flags.AddString("seen", &seen_list, "comma-separated seen labels");
  flags.AddString("backend", &backend,
                  "offline | openai | cache (remote only; default: the "
                  "service's)");
  flags.AddString("addr", &addr, "losae-reasoning HOST:PORT (empty: offline scorer in-process)");
  runtime::AddChannelFlags(flags, "", &server, /*with_token=*/true);
  flags.AddString("world", &world_path, "with --trials: score every trial of this world");
  flags.AddBool("trials", &trials, "rank, per trial, the object the target was placed next to");
  flags.AddBool("json", &as_json, "JSON output");
  flags.AddDuration("timeout", &timeout, "deadline of each remote call");
  flags.AddString("embeddings", &embeddings, "word vectors for the in-process scorer");
  flags.AddString("wordnet_dir", &wordnet_dir, "WordNet for the in-process scorer");
  bool help = false;
  absl::StatusOr<std::vector<std::string>> positional =
      ParseCommandFlags(flags, args, CommandEnvPrefix("score"), &help);
  if (help) return 0;
  const bool query = !target.empty() && !seen_list.empty();
  if (!positional.ok() || !positional->empty() || (query == (trials && !world_path.empty()))) {
    std::fprintf(stderr,
                 "usage: losae score --target T --seen \"a,b,c\" [--backend B] [--addr A]\n"
                 "       losae score --world FILE --trials [--addr A]\n");
    return 2;
  }
  std::unique_ptr<ScoreSource> source;
  if (!addr.empty()) {
    absl::StatusOr<std::shared_ptr<grpc::Channel>> channel = runtime::MakeChannel(server);
    if (!channel.ok()) {
      std::fprintf(stderr, "losae score: %s\n", std::string(channel.status().message()).c_str());
      return 2;
    }
    source = std::make_unique<RemoteSource>(addr, *std::move(channel), backend, timeout);
  } else {
    if (!backend.empty() && backend != "offline") {
      std::fputs("losae score: only the offline backend runs in-process; use --addr\n", stderr);
      return 2;
    }
    auto scorer = reasoning::OfflineScorer::Load(
        embeddings.empty() ? reasoning::DefaultEmbeddingsPath() : embeddings, wordnet_dir);
    if (!scorer.ok()) {
      std::fprintf(stderr, "losae score: %s\n", std::string(scorer.status().message()).c_str());
      return 1;
    }
    source = std::make_unique<OfflineSource>(*std::move(scorer));
  }
  if (!query) return Trials(*source, world_path, as_json);
  std::vector<std::string> seen;
  for (absl::string_view part : absl::StrSplit(seen_list, ',', absl::SkipWhitespace())) {
    seen.emplace_back(absl::StripAsciiWhitespace(part));
  }
  absl::StatusOr<Scored> scored = source->Score(target, seen, {});
  if (!scored.ok()) {
    std::fprintf(stderr, "losae score: %s\n", std::string(scored.status().message()).c_str());
    return 1;
  }
  if (as_json) {
    nlohmann::json out = {{"target", target},
                          {"backend", scored->backend},
                          {"degraded", scored->degraded},
                          {"scores", nlohmann::json::object()}};
    for (const auto& [label, p] : scored->scores) out["scores"][label] = p;
    std::puts(out.dump(2).c_str());
    return 0;
  }
  PrintDistribution(target, *scored);
  return 0;
}

}  // namespace losae::cli
