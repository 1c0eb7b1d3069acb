// Fakes of what the fleet calls, faithful on their side of the wire: an orchestrator that runs an
// episode per FindObject over its share (events as it goes, cancel, a stream broken when its
// process "dies") and an exploration per Explore; reasoning that weighs every kind alike.
#ifndef LOSAE_TESTS_FLEET_FLEET_FAKES_H_
#define LOSAE_TESTS_FLEET_FLEET_FAKES_H_

#include <atomic>
#include <chrono>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "services/fleet/core/fleet_clients.h"
#include "services/orchestrator/core/clients.h"

namespace losae::fleet::fakes {

// The farm: a line a0 … a9, 10 m apart, one remembered object at each waypoint.
struct Farm {
  v1::GetFarmResponse farm;
  std::string target_waypoint;  // empty: the target is nowhere
};

inline Farm LineFarm(int n, const std::string& target_at) {
  Farm f;
  f.target_waypoint = target_at;
  for (int i = 0; i < n; ++i) {
    v1::Waypoint* w = f.farm.mutable_map()->add_waypoints();
    w->set_id("a" + std::to_string(i));
    w->set_x(10.0 * i);
    if (i > 0) {
      v1::Edge* e = f.farm.mutable_map()->add_edges();
      e->set_from("a" + std::to_string(i - 1));
      e->set_to("a" + std::to_string(i));
    }
    v1::SeenObject* o = f.farm.add_objects();
    o->set_label(i % 2 ? "bucket" : "crate");
    o->set_waypoint_id(w->id());
    o->set_state(v1::OBJECT_STATE_PRESENT);
  }
  return f;
}

class FakeOrchestrator final : public RobotOrchestrator {
 public:
  FakeOrchestrator(const Farm* farm, std::string start, int stop_ms)
      : farm_(farm), at_(std::move(start)), stop_ms_(stop_ms) {}

  // The process dies after this many stops of its next episode (its stream breaks).
  std::atomic<int> die_after_stops{-1};
  // After its share's remembered places, this many second looks, round them again (as an
  // orchestrator's side views), before the places where nothing is remembered and NOT_FOUND.
  std::atomic<int> second_looks{0};
  // Shared by the fleet's fakes: the target's place shows nothing on this many looks at it.
  std::atomic<int>* target_misses = nullptr;
  std::atomic<bool> dead{false};
  std::atomic<int> episodes{0};
  // Each stop's looks take this long after its walk (stop_ms), in SCANNING; 0: none.
  std::atomic<int> scan_ms{0};
  // As a real orchestrator does, a cancel takes effect once the stop the robot is walking to or
  // looking at is over (a find there recorded), not at once.
  std::atomic<bool> ends_its_stop_before_a_cancel{false};
  // How it says it prices its work (GetRobotStatus), before the search; unset: says nothing, as
  // an orchestrator older than the field.
  void ReportPace(const v1::TimeModel& time_model, double look_around_seconds) {
    std::lock_guard<std::mutex> lock(mu_);
    time_model_ = time_model;
    look_around_seconds_ = look_around_seconds;
  }

  absl::StatusOr<v1::ResolveTargetResponse> ResolveTarget(const std::string& text) override {
    if (dead) return absl::UnavailableError("connection refused");
    v1::ResolveTargetResponse r;
    r.set_resolved_label(text);
    return r;
  }
  absl::StatusOr<v1::GetFarmResponse> GetFarm() override {
    if (dead) return absl::UnavailableError("connection refused");
    return farm_->farm;
  }
  absl::StatusOr<v1::GetRobotStatusResponse> RobotStatus(bool connect) override {
    if (dead) return absl::UnavailableError("connection refused");
    std::lock_guard<std::mutex> lock(mu_);
    v1::GetRobotStatusResponse s;
    s.set_connected(true);
    s.set_motors_on(true);
    s.set_localized(true);
    s.set_waypoint_id(at_);
    s.mutable_estop()->set_stop_level("NONE");
    if (time_model_.has_value()) {
      *s.mutable_time_model() = *time_model_;
      s.set_look_around_seconds(look_around_seconds_);
    }
    return s;
  }
  absl::Status FindObject(const v1::FindObjectRequest& request,
                          const std::function<void(const v1::EpisodeEvent&)>& on_event,
                          StreamAbort* abort) override {
    if (dead) return absl::UnavailableError("connection refused");
    std::atomic<bool> aborted{false};
    abort->Set([&aborted] { aborted = true; });
    v1::Episode episode;
    {
      std::lock_guard<std::mutex> lock(mu_);
      episode.set_id(absl::StrCat("ep-", ++episodes));
      *episode.mutable_request() = request;
      current_ = episode.id();
      cancel_ = false;
    }
    // As an orchestrator's: once the search is under way every event names the stop walked to
    // or searched (the find's walk-up too).
    std::string current;
    const auto emit = [&](v1::EpisodeState state, const v1::StopResult* stop) {
      v1::EpisodeEvent e;
      e.set_episode_id(episode.id());
      e.set_state(state);
      e.set_distance_walked(episode.distance_walked());
      if (stop != nullptr) *e.mutable_stop() = *stop;
      e.set_current_waypoint_id(current);
      on_event(e);
    };
    emit(v1::EPISODE_STATE_REASONING, nullptr);
    int stops = 0;
    v1::EpisodeState end = v1::EPISODE_STATE_NOT_FOUND;
    std::vector<std::string> route, unremembered;
    for (const std::string& w : request.waypoint_ids())
      (Remembered(w) ? route : unremembered).push_back(w);
    const size_t remembered = route.size();
    for (int i = 0; i < second_looks && remembered > 0; ++i)
      route.push_back(route[static_cast<size_t>(i) % remembered]);
    route.insert(route.end(), unremembered.begin(), unremembered.end());
    for (const std::string& w : route) {
      current = w;
      emit(v1::EPISODE_STATE_NAVIGATING, nullptr);
      std::this_thread::sleep_for(std::chrono::milliseconds(stop_ms_));
      if (scan_ms > 0) {
        emit(v1::EPISODE_STATE_SCANNING, nullptr);
        std::this_thread::sleep_for(std::chrono::milliseconds(scan_ms));
      }
      if (aborted) {
        abort->Clear();
        return absl::CancelledError("stream cancelled");
      }
      {
        std::lock_guard<std::mutex> lock(mu_);
        if (cancel_ && !ends_its_stop_before_a_cancel) {
          end = v1::EPISODE_STATE_CANCELLED;
          break;
        }
        at_ = w;
      }
      if (die_after_stops >= 0 && stops >= die_after_stops) {
        dead = true;
        abort->Clear();
        return absl::UnavailableError("Socket closed");
      }
      v1::StopResult stop;
      stop.set_waypoint_id(w);
      stop.set_found(w == farm_->target_waypoint &&
                     (target_misses == nullptr || target_misses->fetch_sub(1) <= 0));
      episode.set_distance_walked(episode.distance_walked() + 10);
      *episode.add_stops() = stop;
      ++stops;
      emit(v1::EPISODE_STATE_SCANNING, &stop);
      if (stop.found()) {
        episode.set_found(true);
        episode.set_found_waypoint_id(w);
      }
      bool cancelled_now = false;
      {
        std::lock_guard<std::mutex> lock(mu_);
        cancelled_now = cancel_;
      }
      if (cancelled_now && ends_its_stop_before_a_cancel) {
        end = v1::EPISODE_STATE_CANCELLED;
        break;
      }
      if (stop.found()) {
        emit(v1::EPISODE_STATE_APPROACHING, nullptr);
        episode.set_found(true);
        episode.set_found_waypoint_id(w);
        end = v1::EPISODE_STATE_SUCCEEDED;
        break;
      }
    }
    episode.set_state(end);
    {
      std::lock_guard<std::mutex> lock(mu_);
      records_[episode.id()] = episode;
    }
    emit(end, nullptr);
    abort->Clear();
    return absl::OkStatus();
  }
  // Sweeps its share's waypoints in order, an event each, then DONE; dies as FindObject does.
  absl::Status Explore(const v1::ExploreRequest& request,
                       const std::function<void(const v1::ExploreEvent&)>& on_event,
                       StreamAbort*) override {
    if (dead) return absl::UnavailableError("connection refused");
    int swept = 0;
    double walked = 0;
    std::vector<std::string> route(request.waypoint_ids().begin(), request.waypoint_ids().end());
    for (int i = 0; i < second_looks && !route.empty(); ++i)
      route.push_back(request.waypoint_ids(i % request.waypoint_ids_size()));
    for (const std::string& w : route) {
      std::this_thread::sleep_for(std::chrono::milliseconds(stop_ms_));
      if (die_after_stops >= 0 && swept >= die_after_stops) {
        dead = true;
        return absl::UnavailableError("Socket closed");
      }
      {
        std::lock_guard<std::mutex> lock(mu_);
        at_ = w;
        swept_.push_back(w);
      }
      walked += 10;
      v1::ExploreEvent e;
      e.set_state(v1::EXPLORATION_STATE_RUNNING);
      e.set_waypoint_id(w);
      e.set_waypoint_index(++swept);
      e.set_distance_walked(walked);
      on_event(e);
    }
    v1::ExploreEvent done;
    done.set_state(v1::EXPLORATION_STATE_DONE);
    done.set_done(true);
    done.set_distance_walked(walked);
    // As an orchestrator's: the (shared) memory's size.
    done.set_objects_so_far(farm_->farm.objects_size());
    on_event(done);
    return absl::OkStatus();
  }
  std::vector<std::string> Swept() {
    std::lock_guard<std::mutex> lock(mu_);
    return swept_;
  }
  absl::StatusOr<v1::Episode> GetEpisode(const std::string& id) override {
    if (dead) return absl::UnavailableError("connection refused");
    std::lock_guard<std::mutex> lock(mu_);
    auto it = records_.find(id);
    if (it == records_.end()) return absl::NotFoundError(id);
    return it->second;
  }
  absl::Status CancelEpisode(const std::string& id) override {
    if (dead) return absl::UnavailableError("connection refused");
    std::lock_guard<std::mutex> lock(mu_);
    if (id == current_) cancel_ = true;
    return absl::OkStatus();
  }

 private:
  bool Remembered(const std::string& waypoint) const {
    for (const v1::SeenObject& o : farm_->farm.objects()) {
      if (o.waypoint_id() == waypoint) return true;
    }
    return false;
  }

  const Farm* farm_;
  std::mutex mu_;
  std::string at_;
  const int stop_ms_;
  std::string current_;
  bool cancel_ = false;
  std::map<std::string, v1::Episode> records_;
  std::vector<std::string> swept_;
  std::optional<v1::TimeModel> time_model_;
  double look_around_seconds_ = 0;
};

// Every remembered kind alike.
class EvenReasoning final : public orchestrator::ReasoningClient {
 public:
  absl::StatusOr<v1::ScoreObjectsResponse> ScoreObjects(const v1::ScoreObjectsRequest& r) override {
    v1::ScoreObjectsResponse out;
    for (const std::string& l : r.seen_labels()) {
      v1::ScoredObject* s = out.add_scores();
      s->set_label(l);
      s->set_probability(1.0 / r.seen_labels_size());
    }
    return out;
  }
  absl::StatusOr<v1::ScoreRoomsResponse> ScoreRooms(const v1::ScoreRoomsRequest&) override {
    return absl::UnimplementedError("");
  }
  absl::StatusOr<v1::SimilarityResponse> Similarity(const v1::SimilarityRequest&) override {
    return absl::UnimplementedError("");
  }
  absl::StatusOr<v1::ResolveLabelResponse> ResolveLabel(const v1::ResolveLabelRequest&) override {
    return absl::UnimplementedError("");
  }
};

}  // namespace losae::fleet::fakes

#endif  // LOSAE_TESTS_FLEET_FLEET_FAKES_H_
