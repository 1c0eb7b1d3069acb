// losae-eval: the paper's Table 1 (sim: SR, SPL) and Table 2 (offline: path efficiency) on any
// farm, every trial from K starts, every method, reproducibly. See tools/eval/evaluation.h.
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/time/clock.h"
#include "common/config/flags.h"
#include "common/runtime/channel.h"
#include "common/search/belief.h"
#include "common/search/look_plan.h"
#include "common/search/search_policy.h"
#include "common/search/search_spec.h"
#include "common/search/time_left.h"
#include "common/world/world.h"
#include "google/protobuf/util/time_util.h"
#include "grpcpp/client_context.h"
#include "grpcpp/create_channel.h"
#include "grpcpp/security/credentials.h"
#include "losae/v1/fleet.grpc.pb.h"
#include "losae/v1/orchestrator.grpc.pb.h"
#include "losae/v1/reasoning.grpc.pb.h"
#include "losae/v1/sim_control.grpc.pb.h"
#include "services/reasoning/core/embeddings.h"
#include "services/reasoning/core/offline_scorer.h"
#include "tools/eval/evaluation.h"
#include "tools/sim_requests/place_target.h"

namespace losae::eval {
namespace {

struct Flags {
  std::vector<std::string> worlds;
  std::string mode = "offline";
  std::string methods =
      "default,uniform,oracle,losae,expected_distance,room_search,hottest_object,hottest_waypoint,"
      "object_order,waypoint_order,default+replan,losae+replan";
  int starts = 10;
  uint64_t seed = 1;
  std::string backend = "offline";
  std::string out = "eval-out";
  int jobs = 2;
  double miss_rate = 0;
  double stop_mass = 1.0;
  int plan_budget_ms = 10;
  losae::runtime::ChannelOptions reasoning = [] {
    losae::runtime::ChannelOptions o;
    o.address = "127.0.0.1:50053";
    return o;
  }();
  losae::runtime::ChannelOptions orchestrator = [] {
    losae::runtime::ChannelOptions o;
    o.address = "127.0.0.1:50051";
    return o;
  }();
  std::string side_views;
  // --side-views, parsed once (sim: unset is the orchestrator's default).
  std::optional<search::SideViews> side_views_choice;
  bool found_prior = false;
  bool move_neighbours = false;
  // Sim: before each episode this fraction of the farm's objects is moved, removed or put back
  // elsewhere, without exploring again (ChurnFarm); the memory is measured after each episode.
  double churn = 0;
  // Sim: after each episode (its memory measured), a refresh of the whole farm (Explore with
  // stale_after 0: every waypoint swept again, its looks updating the memory), as a nightly
  // `losae explore --stale 20h` does on a farm searched by day.
  bool refresh_between = false;
  // Sim: faults injected for every episode (after the trial is staged; the exploration has none).
  double sim_navigation_failure_rate = 0;
  double sim_image_error_rate = 0;
  double sim_false_detection_rate = 0;
  double sim_lookalike_rate = -1;
  losae::runtime::ChannelOptions sim = [] {
    losae::runtime::ChannelOptions o;
    o.address = "127.0.0.1:50060";
    return o;
  }();
  // Sim: a fleet of this many of the simulator's robots (robot k's SimControl on --sim-addr's
  // port + k, named robot-k by losae-fleet at --fleet-addr, as tools/stack.sh --robots N runs
  // them); each trial is searched by robot 0 alone and by the fleet.
  int robots = 1;
  losae::runtime::ChannelOptions fleet = [] {
    losae::runtime::ChannelOptions o;
    o.address = "127.0.0.1:50055";
    return o;
  }();
  // Sim: every robot's time scale (SetTimeScale) for the run; negative: as the simulator has it.
  double sim_time_scale = -1;
  // Sim mode: an exploration, and an episode, end with an error after this long.
  int explore_timeout_s = 3600;
  int episode_timeout_s = 1800;
  std::string wordnet = "/usr/share/wordnet";
  // Offline: the global calibration of reasoning beliefs, and what to learn.
  double calibration_exponent = losae::search::DevelopmentCalibration().exponent;
  double calibration_mix = losae::search::DevelopmentCalibration().mix;
  bool fit_calibration = false;
  bool learn_online = false;
  int calibration_min_episodes = 10;
  losae::search::BeliefCalibration Calibration() const {
    return {calibration_exponent, calibration_mix, 0};
  }
};

// Every call the harness makes ends: a reply or DEADLINE_EXCEEDED after `seconds`.
constexpr int kCallSeconds = 60;
void WithDeadline(grpc::ClientContext& context, int seconds) {
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(seconds));
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// Memoised per query: every start and method of a trial asks the same questions.
class CachedReasoner {
 public:
  using Fn = Reasoner::Fn;
  Fn Wrap(const std::string& kind, Fn fn) {
    return [this, kind, fn](const std::string& target, const std::vector<std::string>& labels,
                            const std::vector<std::vector<std::string>>& places)
               -> absl::StatusOr<std::map<std::string, double>> {
      std::string key = absl::StrCat(kind, "|", target, "|", absl::StrJoin(labels, "|"));
      for (const std::vector<std::string>& place : places) {
        absl::StrAppend(&key, "|(", absl::StrJoin(place, "|"), ")");
      }
      {
        std::lock_guard<std::mutex> lock(mu_);
        auto it = cache_.find(key);
        if (it != cache_.end()) return it->second;
      }
      absl::StatusOr<std::map<std::string, double>> result = fn(target, labels, places);
      if (result.ok()) {
        std::lock_guard<std::mutex> lock(mu_);
        cache_[key] = *result;
      }
      return result;
    };
  }

 private:
  std::mutex mu_;
  std::map<std::string, std::map<std::string, double>> cache_;
};

// What reasoning answered the harness: how many distinct queries, and how many came back
// degraded. Keyed by query, so that two episodes asking the same question at once count once.
struct ReasoningTally {
  std::mutex mu;
  std::map<std::string, bool> degraded_by_query;
  std::string example;
  void Add(const std::string& target, const std::vector<std::string>& labels, bool was_degraded,
           const std::string& reason) {
    std::lock_guard<std::mutex> lock(mu);
    bool& degraded = degraded_by_query[absl::StrCat(target, "|", absl::StrJoin(labels, "|"))];
    degraded = degraded || was_degraded;
    if (was_degraded && example.empty()) example = reason;
  }
  int answers() {
    std::lock_guard<std::mutex> lock(mu);
    return static_cast<int>(degraded_by_query.size());
  }
  int degraded() {
    std::lock_guard<std::mutex> lock(mu);
    int n = 0;
    for (const auto& [query, d] : degraded_by_query) n += d;
    return n;
  }
};

absl::StatusOr<Reasoner> MakeReasoner(const Flags& f, CachedReasoner& cache,
                                      const std::shared_ptr<ReasoningTally>& tally,
                                      std::shared_ptr<reasoning::OfflineScorer>* offline) {
  Reasoner r;
  if (f.backend == "offline") {
    absl::StatusOr<std::unique_ptr<reasoning::OfflineScorer>> scorer =
        reasoning::OfflineScorer::Load(reasoning::DefaultEmbeddingsPath(), f.wordnet);
    if (!scorer.ok()) return scorer.status();
    *offline = std::move(*scorer);
    reasoning::OfflineScorer* s = offline->get();
    auto as_map = [](const absl::StatusOr<reasoning::ScoreResult>& result)
        -> absl::StatusOr<std::map<std::string, double>> {
      if (!result.ok()) return result.status();
      std::map<std::string, double> out;
      for (const reasoning::LabelScore& l : result->scores) out[l.label] = l.probability;
      return out;
    };
    r.score_objects = cache.Wrap(
        "objects", [s, as_map, tally](const std::string& t, const std::vector<std::string>& l,
                                      const std::vector<std::vector<std::string>>& places) {
          tally->Add(t, l, false, "");
          return as_map(s->ScoreObjectsInPlaces(t, l, places, absl::InfiniteFuture()));
        });
    r.score_rooms =
        cache.Wrap("rooms", [s, as_map](const std::string& t, const std::vector<std::string>& l,
                                        const std::vector<std::vector<std::string>>&) {
          return as_map(s->ScoreRooms(t, l, absl::InfiniteFuture()));
        });
    r.similarity = cache.Wrap("similarity",
                              [s](const std::string& t, const std::vector<std::string>& l,
                                  const std::vector<std::vector<std::string>>&)
                                  -> absl::StatusOr<std::map<std::string, double>> {
                                absl::StatusOr<reasoning::SimilarityResult> result =
                                    s->Similarity(t, l, absl::InfiniteFuture());
                                if (!result.ok()) return result.status();
                                std::map<std::string, double> out;
                                for (const reasoning::LabelSimilarity& x : result->similarities)
                                  out[x.label] = x.similarity;
                                return out;
                              });
    return r;
  }
  if (f.backend != "openai" && f.backend != "cache" && f.backend != "fake") {
    return absl::InvalidArgumentError(
        absl::StrCat("unknown backend \"", f.backend, "\" (offline, openai, cache, fake)"));
  }
  // Through a running losae-reasoning; "fake" is its openai backend pointed at losae-fake-llm.
  absl::StatusOr<std::shared_ptr<grpc::Channel>> channel = losae::runtime::MakeChannel(f.reasoning);
  if (!channel.ok()) return channel.status();
  std::shared_ptr<v1::ReasoningService::Stub> stub = v1::ReasoningService::NewStub(*channel);
  const std::string backend = f.backend == "fake" ? "openai" : f.backend;
  auto call = [stub, backend, tally, addr = f.reasoning.address](const std::string& kind) {
    return [stub, backend, tally, addr, kind](const std::string& t,
                                              const std::vector<std::string>& labels,
                                              const std::vector<std::vector<std::string>>& places)
               -> absl::StatusOr<std::map<std::string, double>> {
      grpc::ClientContext context;
      WithDeadline(context, kCallSeconds);
      std::map<std::string, double> out;
      grpc::Status status;
      if (kind == "objects") {
        v1::ScoreObjectsRequest request;
        request.set_target_label(t);
        request.set_backend(backend);
        for (const std::string& l : labels) request.add_seen_labels(l);
        for (const std::vector<std::string>& place : places) {
          v1::LabelGroup* group = request.add_places();
          for (const std::string& l : place) group->add_labels(l);
        }
        v1::ScoreObjectsResponse response;
        status = stub->ScoreObjects(&context, request, &response);
        for (const v1::ScoredObject& s : response.scores()) out[s.label()] = s.probability();
        if (status.ok()) tally->Add(t, labels, response.degraded(), response.degraded_reason());
      } else if (kind == "rooms") {
        v1::ScoreRoomsRequest request;
        request.set_target_label(t);
        request.set_backend(backend);
        for (const std::string& l : labels) request.add_room_names(l);
        v1::ScoreRoomsResponse response;
        status = stub->ScoreRooms(&context, request, &response);
        for (const v1::RoomScore& s : response.scores()) out[s.room()] = s.probability();
      } else {
        v1::SimilarityRequest request;
        request.set_target_label(t);
        request.set_backend(backend);
        for (const std::string& l : labels) request.add_labels(l);
        v1::SimilarityResponse response;
        status = stub->Similarity(&context, request, &response);
        for (const v1::LabelSimilarity& s : response.similarities())
          out[s.label()] = s.similarity();
      }
      if (!status.ok())
        return absl::UnavailableError(
            absl::StrCat("reasoning at ", addr, ": ", status.error_message()));
      return out;
    };
  };
  r.score_objects = cache.Wrap("objects", call("objects"));
  r.score_rooms = cache.Wrap("rooms", call("rooms"));
  r.similarity = cache.Wrap("similarity", call("similarity"));
  return r;
}

class Progress {
 public:
  explicit Progress(size_t total) : total_(total), start_(absl::Now()) {}
  void Done() {
    const size_t done = ++done_;
    std::lock_guard<std::mutex> lock(mu_);
    const double elapsed = absl::ToDoubleSeconds(absl::Now() - start_);
    if (done != total_ && elapsed - last_ < 0.2) return;
    last_ = elapsed;
    const double eta =
        done > 0 ? elapsed / static_cast<double>(done) * static_cast<double>(total_ - done) : 0;
    const int bar =
        static_cast<int>(30.0 * static_cast<double>(done) / static_cast<double>(total_));
    std::fprintf(stderr, "\r  [%s%s] %zu/%zu episodes  %.1f s elapsed, ETA %.1f s ",
                 std::string(bar, '#').c_str(), std::string(30 - bar, '.').c_str(), done, total_,
                 elapsed, eta);
    if (done == total_) std::fputs("\n", stderr);
  }

 private:
  const size_t total_;
  const absl::Time start_;
  std::atomic<size_t> done_{0};
  std::mutex mu_;
  double last_ = -1;
};

struct Task {
  const world::World* world;
  int trial;
  std::string start;
  Method method;
};

// The time model the orchestrator planned and estimated the episode with (learned from the robot,
// or its defaults); the defaults when the episode does not say.
search::TimeModel EpisodeTimeModel(const v1::Episode& episode) {
  search::TimeModel model;
  const v1::TimeModel& used = episode.time_model();
  if (!episode.has_time_model() || !(used.walk_speed_mps() > 0)) return model;
  model.walk_speed_mps = used.walk_speed_mps();
  model.scan_seconds_per_stop = used.scan_seconds_per_stop();
  model.scan_seconds_per_object = used.scan_seconds_per_object();
  model.find_seconds = used.find_seconds();
  return model;
}

// Each event's seconds_left beside what the episode then took under the time model the episode
// used (Episode.time_model; the defaults when it does not say): the rest of the walk, and
// the looks of the stops searched after the event (each priced as the search prices it); and by
// the clock, from the event to the episode's end.
std::vector<TimeLeftSample> TimeLeftSamples(const v1::Episode& episode,
                                            const world::World& remembered) {
  std::map<std::string, int> objects_at;
  for (const world::Object& o : remembered.objects) ++objects_at[o.waypoint];
  search::SearchSpec spec;
  spec.time = EpisodeTimeModel(episode);
  const search::SearchCosts costs = spec.Costs(nullptr, objects_at);
  const search::TimeModel& model = spec.time;
  std::vector<TimeLeftSample> samples;
  for (int i = 0; i < episode.events_size(); ++i) {
    const v1::EpisodeEvent& event = episode.events(i);
    if (!event.has_seconds_left() || event.state() == v1::EPISODE_STATE_SUCCEEDED ||
        event.state() == v1::EPISODE_STATE_NOT_FOUND || event.state() == v1::EPISODE_STATE_FAILED ||
        event.state() == v1::EPISODE_STATE_CANCELLED) {
      continue;
    }
    double actual =
        std::max(0.0, episode.distance_walked() - event.distance_walked()) / model.walk_speed_mps;
    for (int j = i + 1; j < episode.events_size(); ++j) {
      const v1::EpisodeEvent& later = episode.events(j);
      if (!later.has_stop() || later.stop().skipped()) continue;
      const v1::StopResult& stop = later.stop();
      search::Visit visit;
      visit.waypoint_id = stop.waypoint_id();
      visit.side_views = stop.side_views();
      visit.side_view_labels.assign(stop.side_view_labels().begin(), stop.side_view_labels().end());
      visit.look_around = stop.looked_around();
      // An orchestrator that did not say how it looked: at the remembered objects.
      visit.from_waypoint = stop.from_waypoint() || (!stop.side_views() && !stop.looked_around());
      actual += search::VisitSeconds(costs, visit);
    }
    // The walk up to a find, as the estimate prices it.
    const bool approached = !episode.request().has_approach() || episode.request().approach();
    if (episode.found() && approached) actual += model.find_seconds;
    TimeLeftSample sample{event.seconds_left(), actual};
    if (event.has_seconds_left_p90()) sample.p90_s = event.seconds_left_p90();
    if (event.has_seconds_left_expected_error())
      sample.expected_error_s = event.seconds_left_expected_error();
    if (episode.has_finished() && event.has_time()) {
      sample.wall_s = static_cast<double>(google::protobuf::util::TimeUtil::DurationToMilliseconds(
                          episode.finished() - event.time())) /
                      1000;
    }
    samples.push_back(sample);
  }
  return samples;
}

OfflineOptions OfflineOptionsFrom(const Flags& f) {
  OfflineOptions options;
  options.miss_rate = f.miss_rate;
  options.spec.stop_mass = f.stop_mass;
  options.seed = f.seed;
  options.plan_budget_ms = f.plan_budget_ms;
  options.calibration = f.Calibration();
  return options;
}

// Runs work(0) … work(count − 1) on `jobs` threads; the first error in index order, if any.
absl::Status ForEachIndex(size_t count, int jobs, const std::function<absl::Status(size_t)>& work) {
  std::vector<absl::Status> errors(count);
  std::atomic<size_t> next{0};
  std::vector<std::thread> workers;
  for (int j = 0; j < std::max(1, jobs); ++j) {
    workers.emplace_back([&] {
      for (size_t i = next++; i < count; i = next++) errors[i] = work(i);
    });
  }
  for (std::thread& w : workers) w.join();
  for (const absl::Status& s : errors) {
    if (!s.ok()) return s;
  }
  return absl::OkStatus();
}

absl::StatusOr<std::vector<EpisodeResult>> RunOffline(const std::vector<Task>& tasks,
                                                      Reasoner& reasoner, const Flags& f) {
  std::vector<EpisodeResult> results(tasks.size());
  Progress progress(tasks.size());
  const OfflineOptions options = OfflineOptionsFrom(f);
  absl::Status done = ForEachIndex(tasks.size(), f.jobs, [&](size_t i) {
    absl::StatusOr<EpisodeResult> r = RunOfflineEpisode(
        *tasks[i].world, tasks[i].trial, tasks[i].start, tasks[i].method, reasoner, options);
    progress.Done();
    if (!r.ok()) return r.status();
    results[i] = *std::move(r);
    return absl::OkStatus();
  });
  if (!done.ok()) return done;
  return results;
}

// --learn-online: each farm's episodes in task order (trial by trial), each reasoning method's
// calibration fitted on the farm's earlier trials once `calibration_min_episodes` of them were
// found, as the orchestrator learns from its farm's SUCCEEDED episodes. Farms run in parallel;
// within a farm nothing from a trial is used before the trial is over (its other starts are the
// same question).
absl::StatusOr<std::vector<EpisodeResult>> RunOfflineLearning(const std::vector<Task>& tasks,
                                                              Reasoner& reasoner, const Flags& f) {
  std::vector<EpisodeResult> results(tasks.size());
  std::map<const world::World*, std::vector<size_t>> by_world;
  for (size_t i = 0; i < tasks.size(); ++i) by_world[tasks[i].world].push_back(i);
  std::vector<const std::vector<size_t>*> farms;
  for (const auto& [w, indices] : by_world) farms.push_back(&indices);
  Progress progress(tasks.size());
  absl::Status done = ForEachIndex(farms.size(), f.jobs, [&](size_t farm) -> absl::Status {
    std::map<std::string, std::vector<search::CalibrationSample>> learned, this_trial;
    int trial = -1;
    for (size_t i : *farms[farm]) {
      const Task& task = tasks[i];
      if (task.trial != trial) {
        for (auto& [method, samples] : this_trial)
          learned[method].insert(learned[method].end(), samples.begin(), samples.end());
        this_trial.clear();
        trial = task.trial;
      }
      OfflineOptions options = OfflineOptionsFrom(f);
      options.calibration = search::FarmCalibration(learned[task.method.name()], f.Calibration(),
                                                    f.calibration_min_episodes);
      absl::StatusOr<EpisodeResult> r =
          RunOfflineEpisode(*task.world, task.trial, task.start, task.method, reasoner, options);
      progress.Done();
      if (!r.ok()) return r.status();
      results[i] = *std::move(r);
      if (results[i].found && !results[i].raw_belief.empty())
        this_trial[task.method.name()].push_back({results[i].raw_belief, results[i].true_waypoint});
    }
    return absl::OkStatus();
  });
  if (!done.ok()) return done;
  return results;
}

// Stages one change of the farm in the simulator, after its Reset restored it: every object of
// the label removed, then the one put where it now stands (a --churn change, every change so far
// staged again in order; or a --move-neighbours carry).
absl::Status StageChurn(v1::SimControl::Stub& sim, const ChurnOp& op) {
  grpc::ClientContext remove_context;
  WithDeadline(remove_context, kCallSeconds);
  v1::RemoveObjectRequest remove;
  remove.set_label(op.label);
  v1::RemoveObjectResponse removed;
  grpc::Status status = sim.RemoveObject(&remove_context, remove, &removed);
  if (!status.ok() && status.error_code() != grpc::StatusCode::NOT_FOUND)
    return absl::UnavailableError(absl::StrCat("sim RemoveObject: ", status.error_message()));
  if (op.kind == ChurnOp::Kind::kRemove) return absl::OkStatus();
  grpc::ClientContext place_context;
  WithDeadline(place_context, kCallSeconds);
  const v1::PlaceObjectRequest place = tools::PlaceObjectAt(op.label, op.waypoint, op.xyz, op.marker_id);
  v1::PlaceObjectResponse placed;
  status = sim.PlaceObject(&place_context, place, &placed);
  if (!status.ok())
    return absl::UnavailableError(absl::StrCat("sim PlaceObject: ", status.error_message()));
  return absl::OkStatus();
}

// The labels the farm's trials stage as targets.
std::set<std::string> TrialTargets(const world::World& w) {
  std::set<std::string> targets;
  for (const world::Trial& t : w.trials) targets.insert(t.target);
  return targets;
}

absl::StatusOr<v1::ListObjectsResponse> ListMemory(v1::SearchOrchestrator::Stub& orchestrator) {
  grpc::ClientContext list_context;
  WithDeadline(list_context, kCallSeconds);
  v1::ListObjectsResponse listed;
  grpc::Status status = orchestrator.ListObjects(&list_context, {}, &listed);
  if (!status.ok()) return absl::UnavailableError(absl::StrCat("ListObjects: ", status.error_message()));
  return listed;
}

// One Explore to its end, its progress on stderr: the metres it walked.
absl::StatusOr<double> ExploreFarm(v1::SearchOrchestrator::Stub& orchestrator,
                                   const std::string& farm, const v1::ExploreRequest& request,
                                   const Flags& f) {
  grpc::ClientContext context;
  WithDeadline(context, f.explore_timeout_s);
  auto reader = orchestrator.Explore(&context, request);
  v1::ExploreEvent event;
  double walked = 0;
  const char* doing = request.has_stale_after() ? "refreshing" : "exploring";
  while (reader->Read(&event)) {
    walked = std::max(walked, event.distance_walked());
    std::fprintf(stderr, "\r  %s %s: waypoint %d/%d, %d objects   ", doing, farm.c_str(),
                 event.waypoint_index(), event.waypoint_count(), event.objects_so_far());
  }
  std::fputs("\n", stderr);
  const grpc::Status status = reader->Finish();
  if (!status.ok())
    return absl::UnavailableError(absl::StrCat("Explore: ", status.error_message()));
  return walked;
}

// The memory as the orchestrator holds it now, gone objects and trial targets left out.
absl::StatusOr<std::vector<world::Object>> RememberedNow(v1::SearchOrchestrator::Stub& orchestrator,
                                                         const world::World& w) {
  const std::set<std::string> targets = TrialTargets(w);
  absl::StatusOr<v1::ListObjectsResponse> listed = ListMemory(orchestrator);
  if (!listed.ok()) return listed.status();
  std::vector<world::Object> out;
  for (const v1::SeenObject& o : listed->objects()) {
    if (o.state() == v1::OBJECT_STATE_GONE || targets.count(o.label())) continue;
    out.push_back({o.label(), o.waypoint_id(), o.position().x(), o.position().y(), o.position().z(),
                   std::nullopt});
  }
  return out;
}

// Forgets what the memory learned of the trials' targets (a search that updates the memory keeps
// its find): each trial stages its own target, and its other starts would otherwise know where it is.
absl::Status ForgetTargets(v1::SearchOrchestrator::Stub& orchestrator, const world::World& w) {
  const std::set<std::string> targets = TrialTargets(w);
  absl::StatusOr<v1::ListObjectsResponse> listed = ListMemory(orchestrator);
  if (!listed.ok()) return listed.status();
  v1::ForgetObjectsRequest forget;
  for (const v1::SeenObject& o : listed->objects()) {
    if (targets.count(o.label())) forget.add_object_ids(o.id());
  }
  if (forget.object_ids_size() == 0) return absl::OkStatus();
  grpc::ClientContext forget_context;
  WithDeadline(forget_context, kCallSeconds);
  v1::ForgetObjectsResponse forgot;
  const grpc::Status status = orchestrator.ForgetObjects(&forget_context, forget, &forgot);
  if (!status.ok()) return absl::UnavailableError(absl::StrCat("ForgetObjects: ", status.error_message()));
  return absl::OkStatus();
}

constexpr double kBodyHalfLengthM = 0.55;  // Spot is 1.1 m long
constexpr double kSuccessRadiusM = 0.5;

// Where the fleet's robot k (of `robots`) starts a trial whose robot 0 starts at `start`: k·W/N
// waypoints further along the world's list, or the first after that from which it can localize
// (a marker within kFleetStartMarkerM: the simulator's fiducial range is 6 m by default). A robot
// put where it cannot localize sits the search out, and the trial measures one robot fewer.
constexpr double kFleetStartMarkerM = 5.0;

std::string FleetStart(const world::World& w, const std::string& start, int k, int robots) {
  const size_t n = w.waypoints.size();
  size_t at = 0;
  for (size_t i = 0; i < n; ++i)
    if (w.waypoints[i].id == start) at = i;
  const size_t first = (at + static_cast<size_t>(k) * n / static_cast<size_t>(robots)) % n;
  for (size_t step = 0; step < n; ++step) {
    const world::Waypoint& candidate = w.waypoints[(first + step) % n];
    for (const world::Object& o : w.objects) {
      if (o.marker_id.has_value() &&
          std::hypot(o.x - candidate.x, o.y - candidate.y) <= kFleetStartMarkerM)
        return candidate.id;
    }
  }
  return w.waypoints[first].id;
}

absl::StatusOr<std::vector<EpisodeResult>> RunSim(const std::vector<Task>& tasks,
                                                  const std::vector<world::World>& worlds,
                                                  const std::vector<std::vector<std::optional<NeighbourMove>>>& moves,
                                                  const std::vector<std::string>& world_paths,
                                                  const Flags& f, Reasoner& reasoner,
                                                  std::vector<MemoryAccuracy>* memory) {
  OfflineOptions twin_options;  // each episode's offline twin: the same policy on the graph
  twin_options.spec.stop_mass = f.stop_mass;
  twin_options.plan_budget_ms = f.plan_budget_ms;
  if (f.side_views_choice.has_value()) twin_options.spec.side_views = *f.side_views_choice;
  absl::StatusOr<std::shared_ptr<grpc::Channel>> orchestrator_channel =
      losae::runtime::MakeChannel(f.orchestrator);
  if (!orchestrator_channel.ok()) return orchestrator_channel.status();
  auto orchestrator = v1::SearchOrchestrator::NewStub(*orchestrator_channel);
  absl::StatusOr<std::shared_ptr<grpc::Channel>> sim_channel = losae::runtime::MakeChannel(f.sim);
  if (!sim_channel.ok()) return sim_channel.status();
  auto sim = v1::SimControl::NewStub(*sim_channel);
  // --robots: the fleet, and each robot's own SimControl (robot 0's is `sim`).
  std::unique_ptr<v1::FleetService::Stub> fleet;
  std::vector<std::unique_ptr<v1::SimControl::Stub>> sims;
  sims.push_back(nullptr);
  if (f.robots > 1) {
    absl::StatusOr<std::shared_ptr<grpc::Channel>> fleet_channel = losae::runtime::MakeChannel(f.fleet);
    if (!fleet_channel.ok()) return fleet_channel.status();
    fleet = v1::FleetService::NewStub(*fleet_channel);
    const size_t colon = f.sim.address.rfind(':');
    int sim_port = 0;
    if (colon == std::string::npos || !absl::SimpleAtoi(f.sim.address.substr(colon + 1), &sim_port))
      return absl::InvalidArgumentError(absl::StrCat("--sim-addr ", f.sim.address, " has no port"));
    for (int k = 1; k < f.robots; ++k) {
      losae::runtime::ChannelOptions robot_sim = f.sim;
      robot_sim.address = absl::StrCat(f.sim.address.substr(0, colon), ":", sim_port + k);
      absl::StatusOr<std::shared_ptr<grpc::Channel>> channel = losae::runtime::MakeChannel(robot_sim);
      if (!channel.ok()) return channel.status();
      sims.push_back(v1::SimControl::NewStub(*channel));
    }
  }
  const auto sim_of = [&](int k) { return k == 0 ? sim.get() : sims[static_cast<size_t>(k)].get(); };
  if (f.sim_time_scale >= 0) {
    for (int k = 0; k < std::max(1, f.robots); ++k) {
      grpc::ClientContext context;
      WithDeadline(context, kCallSeconds);
      v1::SetTimeScaleRequest scale;
      scale.set_time_scale(f.sim_time_scale);
      // The fleet's robots keep pace with each other looks included.
      scale.set_pace_looks(f.robots > 1);
      v1::SetTimeScaleResponse scaled;
      grpc::Status status = sim_of(k)->SetTimeScale(&context, scale, &scaled);
      if (!status.ok())
        return absl::UnavailableError(absl::StrCat("sim SetTimeScale: ", status.error_message()));
    }
  }
  std::vector<EpisodeResult> results;
  Progress progress(tasks.size());
  const world::World* current = nullptr;
  world::World remembered;  // the current farm with the objects its exploration remembered
  // --churn: the current farm's objects now, those removed from it, every change so far, and how
  // many episodes it has had.
  std::vector<world::Object> farm_now, farm_removed;
  std::vector<ChurnOp> farm_changes;
  int farm_episode = 0;
  for (const Task& task : tasks) {
    const world::World& w = *task.world;
    // Under --churn the target lies by its neighbour wherever that now stands (set below).
    world::Trial t = w.trials[static_cast<size_t>(task.trial)];
    if (current != task.world) {
      // A new farm: load it into the simulator, forget the last one, explore this one.
      current = task.world;
      const size_t index = static_cast<size_t>(task.world - worlds.data());
      grpc::ClientContext reset_context;
      WithDeadline(reset_context, kCallSeconds);
      v1::ResetRequest reset;
      reset.set_world_json(ReadFile(world_paths[index]));
      reset.set_seed(f.seed);
      v1::ResetResponse reset_response;
      grpc::Status status = sim->Reset(&reset_context, reset, &reset_response);
      if (!status.ok())
        return absl::UnavailableError(absl::StrCat("sim Reset: ", status.error_message()));
      grpc::ClientContext forget_context;
      WithDeadline(forget_context, kCallSeconds);
      v1::ForgetObjectsRequest forget;
      forget.set_all(true);
      v1::ForgetObjectsResponse forgot;
      status = orchestrator->ForgetObjects(&forget_context, forget, &forgot);
      if (!status.ok())
        return absl::UnavailableError(absl::StrCat("orchestrator: ", status.error_message()));
      if (absl::StatusOr<double> explored = ExploreFarm(*orchestrator, w.name, {}, f);
          !explored.ok()) {
        return explored.status();
      }
      // The offline twins search what the robot remembers, as the orchestrator does: they then
      // differ from the sim episodes only in how a stop is observed.
      grpc::ClientContext list_context;
      WithDeadline(list_context, kCallSeconds);
      v1::ListObjectsResponse remembered_objects;
      status = orchestrator->ListObjects(&list_context, {}, &remembered_objects);
      if (!status.ok())
        return absl::UnavailableError(absl::StrCat("ListObjects: ", status.error_message()));
      remembered = w;
      remembered.objects.clear();
      for (const v1::SeenObject& o : remembered_objects.objects()) {
        remembered.objects.push_back({o.label(), o.waypoint_id(), o.position().x(),
                                      o.position().y(), o.position().z(), std::nullopt});
      }
      memory->push_back(MeasureMemory(w.name, w.objects, remembered.objects));
      farm_now = w.objects;
      farm_removed.clear();
      farm_changes.clear();
      farm_episode = 0;
      const MemoryAccuracy& m = memory->back();
      std::fprintf(stderr, "  remembered %d of %d objects, median error %.3f m\n", m.matched,
                   m.placed, m.median_error_m);
    }
    grpc::ClientContext reset_context;
    WithDeadline(reset_context, kCallSeconds);
    v1::ResetRequest reset;  // the same farm again, the robot at the start, the target placed anew
    reset.set_seed(f.seed);
    reset.set_start_waypoint_id(task.start);
    v1::ResetResponse reset_response;
    grpc::Status status = sim->Reset(&reset_context, reset, &reset_response);
    if (!status.ok())
      return absl::UnavailableError(absl::StrCat("sim Reset: ", status.error_message()));
    // The fleet's other robots at their starts, spread over the farm from robot 0's (the same
    // for the one-robot search, where they stand aside).
    for (int k = 1; k < f.robots; ++k) {
      v1::ResetRequest robot_reset;
      robot_reset.set_seed(f.seed + static_cast<uint64_t>(k));
      robot_reset.set_start_waypoint_id(FleetStart(w, task.start, k, f.robots));
      grpc::ClientContext robot_context;
      WithDeadline(robot_context, kCallSeconds);
      status = sim_of(k)->Reset(&robot_context, robot_reset, &reset_response);
      if (!status.ok())
        return absl::UnavailableError(absl::StrCat("sim Reset robot ", k, ": ", status.error_message()));
    }
    if (f.churn > 0) {
      // A new day: the changes since the last episode, then every change so far staged again.
      for (ChurnOp& op : ChurnFarm(w, &farm_now, &farm_removed, f.churn, f.seed, farm_episode))
        farm_changes.push_back(std::move(op));
      for (const ChurnOp& op : farm_changes) {
        if (absl::Status staged = StageChurn(*sim, op); !staged.ok()) return staged;
      }
      t = TrialOnChurnedFarm(w, task.trial, farm_now);
      // Its offline twin searches for it there too.
      remembered.trials[static_cast<size_t>(task.trial)] = t;
    }
    ++farm_episode;
    const std::vector<std::optional<NeighbourMove>>& world_moves =
        moves[static_cast<size_t>(task.world - worlds.data())];
    if (static_cast<size_t>(task.trial) < world_moves.size() &&
        world_moves[static_cast<size_t>(task.trial)].has_value()) {
      const NeighbourMove& move = *world_moves[static_cast<size_t>(task.trial)];
      if (absl::Status carried = StageChurn(
              *sim, {ChurnOp::Kind::kMove, move.label, move.to_waypoint, move.object_xyz,
                     move.marker_id});
          !carried.ok()) {
        return carried;
      }
    }
    grpc::ClientContext place_context;
    WithDeadline(place_context, kCallSeconds);
    const v1::PlaceObjectRequest place = tools::PlaceTrialTarget(w, t);
    v1::PlaceObjectResponse placed;
    status = sim->PlaceObject(&place_context, place, &placed);
    if (!status.ok())
      return absl::UnavailableError(absl::StrCat("sim PlaceObject: ", status.error_message()));
    if (f.sim_navigation_failure_rate > 0 || f.sim_image_error_rate > 0 ||
        f.sim_false_detection_rate > 0 || f.sim_lookalike_rate >= 0) {
      // After Reset (which clears faults): the episode meets them, the staging does not.
      grpc::ClientContext faults_context;
      WithDeadline(faults_context, kCallSeconds);
      v1::SetFaultsRequest faults;
      faults.set_navigation_failure_rate(f.sim_navigation_failure_rate);
      faults.set_image_error_rate(f.sim_image_error_rate);
      faults.set_false_detection_rate(f.sim_false_detection_rate);
      if (f.sim_lookalike_rate >= 0) faults.set_lookalike_rate(f.sim_lookalike_rate);
      v1::SetFaultsResponse set;
      status = sim->SetFaults(&faults_context, faults, &set);
      if (!status.ok())
        return absl::UnavailableError(absl::StrCat("sim SetFaults: ", status.error_message()));
    }

    if (absl::Status forgot = ForgetTargets(*orchestrator, w); !forgot.ok()) return forgot;
    std::optional<bool> neighbour_remembered;
    if (f.churn > 0) {
      absl::StatusOr<std::vector<world::Object>> before = RememberedNow(*orchestrator, w);
      if (!before.ok()) return before.status();
      neighbour_remembered = NeighbourRemembered(w, task.trial, farm_now, *before);
    }
    v1::FindObjectRequest find;
    find.set_target_label(t.target);
    find.set_method(task.method.objective);
    find.set_replan(task.method.replan);
    find.set_stop_mass(f.stop_mass);
    find.set_grasp(false);
    find.set_return_to_start(false);
    find.set_side_views(f.side_views);
    // Off unless asked for: with it, later episodes would learn the answer from earlier ones.
    find.set_use_found_prior(f.found_prior);
    const bool by_fleet = task.method.robots > 1;
    if (by_fleet && fleet == nullptr)
      return absl::InvalidArgumentError("a fleet method needs --robots N > 1 and --fleet-addr");
    grpc::ClientContext find_context;
    WithDeadline(find_context, f.episode_timeout_s);
    auto reader = by_fleet ? fleet->FindObject(&find_context, find)
                           : orchestrator->FindObject(&find_context, find);
    v1::EpisodeEvent event;
    std::string id;
    while (reader->Read(&event)) id = event.episode_id();
    status = reader->Finish();
    if (!status.ok())
      return absl::UnavailableError(absl::StrCat("FindObject: ", status.error_message()));
    grpc::ClientContext get_context;
    WithDeadline(get_context, kCallSeconds);
    v1::GetEpisodeRequest get;
    get.set_episode_id(id);
    v1::Episode episode;
    status = by_fleet ? fleet->GetEpisode(&get_context, get, &episode)
                      : orchestrator->GetEpisode(&get_context, get, &episode);
    if (!status.ok())
      return absl::UnavailableError(absl::StrCat("GetEpisode ", id, ": ", status.error_message()));
    // Every robot's truth: the finder's pose, everyone's walk and clock.
    std::vector<v1::GetGroundTruthResponse> truths;
    for (int k = 0; k < (by_fleet ? task.method.robots : 1); ++k) {
      grpc::ClientContext truth_context;
      WithDeadline(truth_context, kCallSeconds);
      truths.emplace_back();
      status = sim_of(k)->GetGroundTruth(&truth_context, {}, &truths.back());
      if (!status.ok())
        return absl::UnavailableError(absl::StrCat("sim GetGroundTruth: ", status.error_message()));
    }
    int finder = 0;
    if (by_fleet && !episode.robot().empty() &&
        (!absl::StartsWith(episode.robot(), "robot-") ||
         !absl::SimpleAtoi(episode.robot().substr(6), &finder) || finder < 0 ||
         finder >= task.method.robots)) {
      return absl::InvalidArgumentError(absl::StrCat(
          "the fleet names its finder ", episode.robot(), ", not one of robot-0…robot-",
          task.method.robots - 1, " (run it as tools/stack.sh --robots does)"));
    }
    const v1::GetGroundTruthResponse& truth = truths[static_cast<size_t>(finder)];

    absl::StatusOr<world::WaypointGraph> graph = world::BuildGraph(w);
    if (!graph.ok()) return graph.status();
    const std::optional<int> start_node = graph->IndexOf(task.start),
                             goal_node = graph->IndexOf(t.target_waypoint);
    if (!start_node || !goal_node) {
      return absl::InvalidArgumentError(absl::StrCat(
          w.name, " trial ", task.trial, ": unknown start or target waypoint"));
    }
    const int from = *start_node, goal = *goal_node;
    const double to_waypoint = graph->From(from).distance[static_cast<size_t>(goal)];
    const double last_leg =
        std::hypot(t.target_xyz[0] - graph->x(goal), t.target_xyz[1] - graph->y(goal));
    EpisodeResult r{w.name, task.trial, task.start, t.target, task.method.name()};
    const double dx = truth.robot_pose().position().x() - t.target_xyz[0];
    const double dy = truth.robot_pose().position().y() - t.target_xyz[1];
    // The paper's ε = 0.5 m, from the front of the robot (where the arm grasps from): the body
    // centre is half a body length behind it.
    r.found = episode.state() == v1::EPISODE_STATE_SUCCEEDED &&
              std::hypot(dx, dy) - kBodyHalfLengthM <= kSuccessRadiusM;
    r.failed = episode.state() == v1::EPISODE_STATE_FAILED;
    r.false_find = episode.state() == v1::EPISODE_STATE_SUCCEEDED && !r.found;
    r.unconfirmed_finds = episode.unconfirmed_finds();
    r.neighbour_remembered = neighbour_remembered;
    if (f.churn > 0) {
      absl::StatusOr<std::vector<world::Object>> now = RememberedNow(*orchestrator, w);
      if (!now.ok()) return now.status();
      const MemoryScore score = ScoreMemory(farm_now, *now);
      r.memory_precision = score.precision;
      r.memory_recall = score.recall;
      r.memory_wrong = score.wrong;
      r.memory_missed = score.missed;
    }
    if (f.refresh_between) {
      v1::ExploreRequest refresh;
      refresh.mutable_stale_after();  // zero: every waypoint
      absl::StatusOr<double> walked = ExploreFarm(*orchestrator, w.name, refresh, f);
      if (!walked.ok()) return walked.status();
      r.refresh_m = *walked;
    }
    r.distance_m = 0;
    for (const v1::GetGroundTruthResponse& each : truths) r.distance_m += each.odometer();
    r.seconds = truth.clock_seconds();
    if (!episode.found()) {
      for (const v1::GetGroundTruthResponse& each : truths)
        r.seconds = std::max(r.seconds, each.clock_seconds());
    }
    r.degraded = episode.degraded();
    r.times_learned = episode.time_model().walks() > 0 || episode.time_model().scans() > 0;
    r.priced_walk_speed_mps = episode.time_model().walk_speed_mps();
    r.shortest_m = to_waypoint + last_leg;
    r.spl = r.found ? r.shortest_m / std::max(r.distance_m, r.shortest_m) : 0;
    r.pe = r.found ? std::min(1.0, r.shortest_m / std::max(r.distance_m, 1e-9)) : 0;
    r.stops_visited = episode.stops_size();
    if (episode.plans_size() > 0) {
      for (const v1::PlannedStop& stop : episode.plans(0).stops())
        r.first_plan.push_back(stop.waypoint_id());
    }
    for (const v1::StopResult& stop : episode.stops()) {
      if (stop.skipped() || stop.waypoint_id() != t.target_waypoint) continue;
      r.target_stop_searched = true;
      r.seen_on_first_visit = stop.found();
      break;
    }
    // A fleet's events are its robots' parts, each with its own estimate: no one ETA to judge.
    if (!by_fleet) r.time_left = TimeLeftSamples(episode, remembered);
    std::vector<search::Candidate> believed;
    for (const v1::ScoredObject& scored : episode.distribution())
      believed.push_back({scored.label(), scored.waypoint_id(), scored.probability()});
    r.belief = search::WaypointShares(believed);
    r.true_waypoint = t.target_waypoint;
    // The twin believes and prices what the orchestrator did: its calibration and time model.
    OfflineOptions twin = twin_options;
    twin.calibration = {episode.calibration().exponent() > 0 ? episode.calibration().exponent() : 1.0,
                        episode.calibration().mix(), 0};
    twin.spec.time = EpisodeTimeModel(episode);
    if (episode.calibration().tail_episodes() > 0) {
      twin.spec.time.miss_rate = episode.calibration().miss_rate();
      twin.spec.unremembered_mass = episode.calibration().unremembered_mass();
    }
    // A fleet's search has no one-robot twin.
    absl::StatusOr<EpisodeResult> twin_result =
        by_fleet ? absl::UnimplementedError("a fleet")
                 : RunOfflineEpisode(remembered, task.trial, task.start, task.method, reasoner, twin);
    if (twin_result.ok()) {
      r.offline_distance_m = twin_result->distance_m;
      r.offline_first_plan = twin_result->first_plan;
    }
    results.push_back(r);
    progress.Done();
  }
  return results;
}

}  // namespace
}  // namespace losae::eval

int main(int argc, char** argv) {
  using namespace losae::eval;
  Flags f;
  losae::config::FlagSet flags(
      "losae-eval",
      "Evaluates search methods on world files: Table 1 (sim) and Table 2 (offline).");
  flags.AddStringList("world", &f.worlds, "a world file (repeatable)");
  flags.AddString("mode", &f.mode,
                  "offline (plans walked on the graph) | sim (episodes on losae-spot-sim)");
  flags.AddString("methods", &f.methods, "comma-separated; each optionally +replan");
  flags.AddInt("starts-per-trial", &f.starts, "starts per trial: its own, then seeded random ones");
  flags.AddUint64("seed", &f.seed, "seed of the random starts and detector misses");
  flags.AddString("backend", &f.backend,
                  "offline (in-process) | openai | cache | fake (through --reasoning-addr)");
  flags.AddString("out", &f.out, "output directory");
  flags.AddInt("jobs", &f.jobs, "offline: episodes in parallel");
  flags.AddDouble("miss-rate", &f.miss_rate,
                  "offline: the detector misses the target with this probability");
  flags.AddDouble("stop-mass", &f.stop_mass,
                  "below 1: give up once the searched stops hold this probability (the "
                  "orchestrator's default before coverage was 0.95); 1: search every place");
  flags.AddInt("plan-budget-ms", &f.plan_budget_ms, "offline: heuristic planning budget per plan");
  flags.AddString("reasoning-addr", &f.reasoning.address,
                  "losae-reasoning, for the openai, cache and fake backends");
  losae::runtime::AddChannelFlags(flags, "reasoning_", &f.reasoning, /*with_token=*/true);
  flags.AddString("orchestrator-addr", &f.orchestrator.address, "sim: losae-orchestrator");
  losae::runtime::AddChannelFlags(flags, "orchestrator_", &f.orchestrator, /*with_token=*/true);
  flags.AddString("sim-addr", &f.sim.address, "sim: losae-spot-sim");
  flags.AddInt("robots", &f.robots,
               "sim: above 1, each trial is searched by robot 0 alone and by a fleet of this many "
               "of the simulator's robots (losae-fleet at --fleet-addr; robot k's SimControl on "
               "--sim-addr's port + k, named robot-k, as tools/stack.sh --robots N runs them)");
  flags.AddString("fleet-addr", &f.fleet.address, "sim, --robots > 1: losae-fleet");
  flags.AddDouble("sim-time-scale", &f.sim_time_scale,
                  "sim: every robot's time scale for the run (0 instant; a fleet needs > 0 for its "
                  "robots to keep pace with each other); negative: as the simulator has it");
  losae::runtime::AddChannelFlags(flags, "sim_", &f.sim, /*with_token=*/true);
  flags.AddInt("explore-timeout-s", &f.explore_timeout_s,
               "sim: an exploration ends with an error after this many seconds");
  flags.AddInt("episode-timeout-s", &f.episode_timeout_s,
               "sim: a FindObject episode ends with an error after this many seconds");
  flags.AddString("side-views", &f.side_views,
                  "second_pass | when_worth_it | every_stop | never (sim default: the orchestrator's)");
  flags.AddBool("found-prior", &f.found_prior,
                "sim: let where a target was last found weigh in (off: episodes stay independent)");
  flags.AddString("wordnet", &f.wordnet, "offline: WordNet directory");
  flags.AddDouble("sim-false-detection-rate", &f.sim_false_detection_rate,
                  "sim: per frame, the chance that the camera shows one object in view as another "
                  "label (a false detection) during the episodes (0..1)");
  flags.AddDouble("sim-lookalike-rate", &f.sim_lookalike_rate,
                  "sim: per frame, the chance an object of one of the world's lookalikes pairs "
                  "shows as its partner (default: the simulator's own)");
  flags.AddDouble("sim-navigation-failure-rate", &f.sim_navigation_failure_rate,
                  "sim: each navigation fails with this chance during the episodes (0..1)");
  flags.AddDouble("sim-image-error-rate", &f.sim_image_error_rate,
                  "sim: each camera capture fails with this chance during the episodes (0..1)");
  flags.AddDouble("churn", &f.churn,
                  "sim: a farm's trials as one sequence of days; before each episode this fraction "
                  "of its objects (seeded by --seed) is moved to another waypoint, removed, or put "
                  "back elsewhere, without exploring again; the memory's precision and recall "
                  "against the farm are measured after each episode (0: today's fixed farm)");
  flags.AddBool("refresh-between", &f.refresh_between,
                "sim: after each episode (its memory measured), sweep the whole farm again as a "
                "nightly `losae explore --stale 20h` would (the looks update the memory)");
  flags.AddBool("move-neighbours", &f.move_neighbours,
                "after the exploration, carry the object each trial's target sits beside (and the "
                "target) to another waypoint chosen by --seed: the memory is then out of date");
  flags.AddDouble("calibration-exponent", &f.calibration_exponent,
                  "offline: the global calibration of reasoning beliefs, p^exponent (default: the "
                  "development farms' fit, as the orchestrator)");
  flags.AddDouble("calibration-mix", &f.calibration_mix,
                  "offline: the global calibration's share spread evenly over the objects");
  flags.AddBool("fit-calibration", &f.fit_calibration,
                "offline: fit the calibration on these episodes (the default's found ones) and "
                "report it; choose it on development farms only");
  flags.AddBool("learn-online", &f.learn_online,
                "offline: each farm's episodes in trial order, each calibrated on the farm's "
                "earlier trials (as the orchestrator learns its farm's), with the curve");
  flags.AddInt("calibration-min-episodes", &f.calibration_min_episodes,
               "offline, --learn-online: a farm's own calibration from this many found episodes");
  losae::config::ParseOrExit(flags, argc, argv);
  if (absl::Status s = f.Calibration().Validate(); !s.ok() || f.calibration_min_episodes < 1) {
    std::fprintf(stderr, "losae-eval: %s\n",
                 s.ok() ? "--calibration-min-episodes must be >= 1" : std::string(s.message()).c_str());
    return 2;
  }
  for (const auto& [name, rate] :
       {std::pair<const char*, double>{"--sim-navigation-failure-rate",
                                       f.sim_navigation_failure_rate},
        {"--sim-image-error-rate", f.sim_image_error_rate},
        {"--sim-false-detection-rate", f.sim_false_detection_rate},
        {"--churn", f.churn}}) {
    if (!(rate >= 0 && rate <= 1)) {
      std::fprintf(stderr, "losae-eval: %s must be within 0..1, got %g\n", name, rate);
      return 2;
    }
  }
  if (f.mode != "sim" && f.churn > 0) {
    std::fputs("losae-eval: --churn is sim only (it changes the simulated farm between episodes)\n",
               stderr);
    return 2;
  }
  if (f.mode != "sim" && f.refresh_between) {
    std::fputs("losae-eval: --refresh-between is sim only (it sweeps the simulated farm)\n", stderr);
    return 2;
  }
  if (f.mode == "sim" && (f.fit_calibration || f.learn_online)) {
    std::fputs("losae-eval: --fit-calibration and --learn-online are offline (in sim the "
               "orchestrator learns its own farm's calibration)\n",
               stderr);
    return 2;
  }
  if (!f.side_views.empty()) {
    absl::StatusOr<losae::search::SideViews> side_views = losae::search::ParseSideViews(f.side_views);
    if (!side_views.ok()) {
      std::fprintf(stderr, "losae-eval: --side-views: %s\n",
                   std::string(side_views.status().message()).c_str());
      return 2;
    }
    f.side_views_choice = *side_views;
  }
  if (f.worlds.empty()) {
    std::fputs("losae-eval: give at least one --world FILE\n", stderr);
    return 2;
  }
  if (f.mode != "offline" && f.mode != "sim") {
    std::fprintf(stderr, "losae-eval: --mode must be offline or sim, not \"%s\"\n", f.mode.c_str());
    return 2;
  }
  if (f.mode == "sim" && f.methods == Flags().methods) {
    // The references need the trial's answer (oracle) or bypass reasoning (uniform): offline only.
    f.methods = "default,losae,expected_distance,room_search,hottest_object,hottest_waypoint";
  }
  absl::StatusOr<std::vector<Method>> methods = ParseMethods(f.methods);
  if (!methods.ok()) {
    std::fprintf(stderr, "losae-eval: %s\n", std::string(methods.status().message()).c_str());
    return 2;
  }
  if (f.mode == "sim") {
    for (const Method& m : *methods) {
      if (m.belief != Belief::kReasoning) {
        std::fprintf(stderr,
                     "losae-eval: method \"%s\" is an offline reference (oracle needs the "
                     "trial's answer, uniform bypasses reasoning); leave it out of --mode sim\n",
                     m.name().c_str());
        return 2;
      }
    }
  }
  if (f.robots < 1 || f.robots > 16 || (f.robots > 1 && f.mode != "sim")) {
    std::fputs("losae-eval: --robots must be within 1..16, and above 1 only with --mode sim\n",
               stderr);
    return 2;
  }
  if (f.robots > 1) {
    // Each method by one robot, then by the fleet, trial by trial.
    std::vector<Method> with_fleet;
    for (const Method& m : *methods) {
      with_fleet.push_back(m);
      Method fleet = m;
      fleet.robots = f.robots;
      fleet.label = absl::StrCat(m.label, " (", f.robots, " robots)");
      with_fleet.push_back(fleet);
    }
    *methods = std::move(with_fleet);
  }
  if (f.starts < 1 || f.jobs < 1 || !(f.miss_rate >= 0 && f.miss_rate < 1) ||
      !(f.stop_mass > 0 && f.stop_mass <= 1)) {
    std::fputs(
        "losae-eval: need --starts-per-trial ≥ 1, --jobs ≥ 1, --miss-rate in [0, 1), --stop-mass "
        "in (0, 1]\n",
        stderr);
    return 2;
  }
  // Every world is checked before any episode runs.
  std::vector<losae::world::World> worlds;
  for (const std::string& path : f.worlds) {
    absl::StatusOr<losae::world::World> w = losae::world::LoadWorldFile(path);
    if (!w.ok()) {
      std::fprintf(stderr, "losae-eval: %s: %s\n", path.c_str(),
                   std::string(w.status().message()).c_str());
      return 2;
    }
    if (w->trials.empty()) {
      std::fprintf(stderr, "losae-eval: %s has no trials\n", path.c_str());
      return 2;
    }
    worlds.push_back(*std::move(w));
  }
  // Per world, per trial: the neighbour carried elsewhere (--move-neighbours).
  std::vector<std::vector<std::optional<NeighbourMove>>> moves(worlds.size());
  if (f.move_neighbours) {
    for (size_t i = 0; i < worlds.size(); ++i) {
      moves[i] = losae::eval::MoveNeighbours(&worlds[i], f.seed);
      for (size_t t = 0; t < moves[i].size(); ++t) {
        if (!moves[i][t].has_value()) continue;
        std::fprintf(stderr, "  %s trial %zu: the %s moved from %s to %s\n",
                     worlds[i].name.c_str(), t, moves[i][t]->label.c_str(),
                     moves[i][t]->from_waypoint.c_str(), moves[i][t]->to_waypoint.c_str());
      }
    }
  }
  std::vector<Task> tasks;
  for (const losae::world::World& w : worlds) {
    for (int t = 0; t < static_cast<int>(w.trials.size()); ++t) {
      for (const std::string& start : TrialStarts(w, t, f.starts, f.seed)) {
        for (const Method& m : *methods) tasks.push_back({&w, t, start, m});
      }
    }
  }
  Outputs outputs{f.mode, f.backend, f.found_prior, {}, *methods, {}, {}, 0, 0, ""};
  outputs.sim_navigation_failure_rate = f.sim_navigation_failure_rate;
  outputs.sim_time_scale = f.mode == "sim" ? f.sim_time_scale : -1;
  outputs.sim_image_error_rate = f.sim_image_error_rate;
  outputs.sim_false_detection_rate = f.sim_false_detection_rate;
  outputs.sim_lookalike_rate = f.sim_lookalike_rate;
  for (const losae::world::World& w : worlds) outputs.worlds.push_back(w.name);
  std::fprintf(stderr,
               "losae-eval: %zu episodes (%zu worlds, %zu methods, %d starts per trial), %s mode, "
               "%s reasoning\n",
               tasks.size(), worlds.size(), methods->size(), f.starts, f.mode.c_str(),
               f.backend.c_str());
  absl::StatusOr<std::vector<EpisodeResult>> results;
  CachedReasoner cache;
  std::shared_ptr<losae::reasoning::OfflineScorer> offline;
  auto tally = std::make_shared<ReasoningTally>();
  absl::StatusOr<Reasoner> reasoner = MakeReasoner(f, cache, tally, &offline);
  if (!reasoner.ok()) {
    std::fprintf(stderr, "losae-eval: %s\n", std::string(reasoner.status().message()).c_str());
    return 1;
  }
  if (f.mode == "offline" && f.learn_online) {
    results = RunOfflineLearning(tasks, *reasoner, f);
  } else if (f.mode == "offline") {
    results = RunOffline(tasks, *reasoner, f);
  } else {
    results = RunSim(tasks, worlds, moves, f.worlds, f, *reasoner, &outputs.memory);
  }
  if (!results.ok()) {
    std::fprintf(stderr, "losae-eval: %s\n", std::string(results.status().message()).c_str());
    return 1;
  }
  outputs.episodes = *std::move(results);
  outputs.calibration = f.Calibration();
  if (f.fit_calibration) {
    outputs.fitted_calibration =
        losae::search::FitCalibration(CalibrationSamplesOf(outputs.episodes, "default"));
    std::fprintf(stderr, "losae-eval: fitted calibration: exponent %.2f, mix %.3f (%d episodes)\n",
                 outputs.fitted_calibration->exponent, outputs.fitted_calibration->mix,
                 outputs.fitted_calibration->episodes);
  }
  if (f.learn_online) {
    outputs.learning_curve = LearningCurve(outputs.episodes, "default", f.Calibration(), 10);
  }
  outputs.reasoning_answers = tally->answers();
  outputs.reasoning_degraded = tally->degraded();
  outputs.degraded_example = tally->example;
  if (outputs.reasoning_degraded > 0) {
    std::fprintf(stderr, "losae-eval: %d of %d reasoning answers were degraded (first: %s)\n",
                 outputs.reasoning_degraded, outputs.reasoning_answers, tally->example.c_str());
  }
  if (const std::string warning = losae::eval::InstantTimesWarning(outputs); !warning.empty())
    std::fprintf(stderr, "losae-eval: warning: %s\n", warning.c_str());
  std::error_code made;
  std::filesystem::create_directories(f.out, made);
  if (made) {
    std::fprintf(stderr, "losae-eval: cannot create %s: %s\n", f.out.c_str(),
                 made.message().c_str());
    return 1;
  }
  const std::string report = ReportMarkdown(outputs);
  for (const auto& [name, text] : {std::pair<const char*, const std::string>{"results.json", ResultsJson(outputs)},
                                   {"report.md", report}}) {
    const std::string path = f.out + "/" + name;
    std::ofstream file(path);
    file << text;
    file.close();
    if (!file) {
      std::fprintf(stderr, "losae-eval: cannot write %s\n", path.c_str());
      return 1;
    }
  }
  if (absl::Status s = WritePlots(outputs, f.out); !s.ok()) {
    std::fprintf(stderr, "losae-eval: %s\n", std::string(s.message()).c_str());
    return 1;
  }
  std::fputs(report.c_str(), stdout);
  std::fprintf(stderr,
               "wrote %s/results.json, report.md, pe.png, spl.png, per_trial.png, calibration.png\n",
               f.out.c_str());
  return 0;
}
