// One FindObject episode as an explicit state machine, one handler per state returning the next:
// REASONING → PLANNING → NAVIGATING ⇄ SCANNING → APPROACHING → GRASPING → RETURNING, ending in
// SUCCEEDED, NOT_FOUND (the give-up rule), FAILED (with the reason) or CANCELLED. The runner only
// executes: what the search is (SearchSpec), the belief, which stop comes next, what an empty stop
// does, when to give up and how a stop is looked at are common/search's, the same session the
// offline evaluator walks; events are built in episode_events, plan requests in plan_request and
// a stop's looks executed in stop_scan. Every step is an event on the episode record, which is
// saved as it grows.
#ifndef LOSAE_SERVICES_ORCHESTRATOR_CORE_EPISODE_RUNNER_H_
#define LOSAE_SERVICES_ORCHESTRATOR_CORE_EPISODE_RUNNER_H_

#include <atomic>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/time/time.h"
#include "common/search/belief.h"
#include "common/search/distance_oracle.h"
#include "common/search/outcome.h"
#include "common/search/search_policy.h"
#include "common/search/search_spec.h"
#include "losae/v1/orchestrator.pb.h"
#include "services/orchestrator/core/clients.h"
#include "services/orchestrator/core/episode_config.h"
#include "services/orchestrator/core/episode_events.h"
#include "services/orchestrator/core/learned_store.h"
#include "services/orchestrator/core/object_memory.h"
#include "services/orchestrator/core/robot_session.h"

namespace losae::orchestrator {

// What the runner needs from the outside; not owned.
struct EpisodeDeps {
  RobotSession* robot;
  ReasoningClient* reasoning;
  PlanningClient* planning;
  PerceptionClient* perception;
  ObjectMemory* memory;
  // What the episode learns from and adds to (the farm's calibration, the robot's time model);
  // null: the configured calibration and the default time model, nothing learned.
  LearnedStore* learned = nullptr;
};

class EpisodeRunner {
 public:
  // `publish` receives the episode after each event (the event is its last), for storage and
  // watchers. `cancelled` is polled between steps. `live`, when set, receives the live events of
  // walks (EpisodeEvent.live), which the episode does not keep.
  EpisodeRunner(EpisodeDeps deps, EpisodeConfig config,
                std::function<void(const v1::Episode&)> publish, const std::atomic<bool>& cancelled,
                std::function<void(const v1::EpisodeEvent&)> live = nullptr)
      : deps_(deps),
        config_(std::move(config)),
        publish_(std::move(publish)),
        live_(std::move(live)),
        cancelled_(cancelled),
        distances_(&deps.robot->graph()) {}

  // `episode` has its id, request and start time; returns it finished.
  v1::Episode Run(v1::Episode episode);

 private:
  enum class Step { kReason, kPlan, kNavigate, kScan, kApproach, kGrasp, kReturn, kDone };
  struct Instance {
    MemoryObject object;
    double probability = 0;
  };
  // The share of the belief at the current stop held by the remembered objects its looks missed.
  double MissedShareAtStop() const;
  // The search policy plans through the planning service; every plan is kept on the episode.
  class ServicePlanner final : public search::StopPlanner {
   public:
    explicit ServicePlanner(EpisodeRunner* runner) : runner_(runner) {}
    absl::StatusOr<std::vector<search::OrderedStop>> Plan(const search::PlanInput& input) override;

   private:
    EpisodeRunner* runner_;
  };
  // The stop being searched and what was seen there.
  struct CurrentStop {
    search::Visit visit;
    v1::StopResult record;
    absl::Time started;
    // What the stop's frames showed and should have, for the memory (every scan of the stop).
    StopObservations observations;
    // The remembered objects its looks should have seen and did not (the memory's misses).
    std::vector<int64_t> missed_ids;
  };
  // The find: the detection, the frame it was in, where.
  struct Find {
    v1::Detection detection;
    v1::DetectRequest view;
    std::string waypoint;
    geometry::Vec3 position{};
  };

  // The handler of `step`, which returns the next.
  Step Handle(Step step);
  // The state handlers.
  Step Reason();
  Step Plan();
  Step Navigate();
  Step ScanStop();
  Step Approach();
  Step GraspTarget();
  Step ReturnToStart();
  // Ends the episode (stows the arm, stamps the end) and returns kDone.
  Step Finish(v1::EpisodeState state, const std::string& message, const std::string& reason = "");
  Step Failed(const std::string& message) {
    return Finish(v1::EPISODE_STATE_FAILED, message, message);
  }
  Step NotFound();
  // Whether the request's distance or time budget is spent (budget_note_ says how).
  bool BudgetSpent();
  // FAILED when the robot cannot move any more (estopped, lease lost for good, motors off), with
  // that as the reason; nullopt for a failure the search can go on after.
  std::optional<Step> EndIfRobotStopped(const absl::Status& status);
  // A stop not searched after all (not reached, no image, or nothing read its frames), with why;
  // FAILED once config_.unsearched_stops_in_a_row stops in a row went unsearched for one cause.
  std::optional<Step> SkipStop(search::Unsearched why, const std::string& reason);
  // Whether `failure` means the robot cannot be reached at all (not one of its services).
  bool RobotUnreachable(const absl::Status& failure);
  // The stop is over (searched or skipped): its odometer and clock, and onto the episode.
  void CloseStop();
  // The robot's learned time model, onto spec_ and the episode.
  void UseLearnedTimeModel();
  // The belief's calibration for this farm, onto the episode; the search's tail masses
  // (search::SearchTail) learned from the same episodes, onto spec_ and the episode.
  search::BeliefCalibration FarmCalibration();
  // The stops of this episode at `waypoint` searched without finding the target.
  int VainSearchesOf(const std::string& waypoint) const;
  // What this episode teaches: its times to the robot's model, its find to the farm's calibration.
  void Learn(v1::EpisodeState state);
  // Whose ETA records this episode reads and adds to: the robot's by the clock when its times are
  // learned; without (an instant simulator, whose clock measures the computer) those of the same
  // robot priced by the time model, so that the ETA is still corrected against what it priced.
  std::string EtaRecordsKey() const;
  // From the first ETA to now under the time model: the metres walked and each stop's looks, and
  // the walk-up and grasp of a find.
  double PricedSecondsSinceFirstEta() const;
  // The target is in the frame `scan` found it in, at this stop.
  Step Found(v1::Detection detection, v1::DetectRequest view);

  // p(target | each remembered object) from reasoning (uniform when it is unavailable);
  // FAILED_PRECONDITION-like endings are returned as a step.
  std::optional<Step> ScoreLabels(const std::vector<MemoryObject>& objects,
                                  std::map<std::string, v1::ScoredObject>* by_label);
  // The found prior's weight (0 when none, or not wanted), and where.
  double FoundPrior(std::optional<FoundRecord>* last);

  void Emit(v1::EpisodeState state, const std::string& message,
            const std::function<void(v1::EpisodeEvent*)>& details = nullptr);
  EventCounters Counters() const;
  void AddMap(v1::EpisodeEvent* event);
  // Walks to `waypoint` (a stop, or the start on the way back), with live events on the way.
  absl::Status WalkTo(const std::string& waypoint);
  void EmitLive(const WalkProgress& progress);
  search::SecondsLeft SecondsLeft();
  bool ReturnWanted() const {
    return Wanted(&v1::FindObjectRequest::has_return_to_start,
                  &v1::FindObjectRequest::return_to_start);
  }
  absl::StatusOr<std::vector<search::OrderedStop>> PlanWithService(const search::PlanInput& input);
  std::vector<search::Remembered> RememberedObjects() const;
  int ObjectsAt(const std::string& waypoint) const;
  double Walked() const { return deps_.robot->distance_walked() - start_distance_; }
  const std::string& Target() const { return episode_.request().target_label(); }
  bool Wanted(bool (v1::FindObjectRequest::*has)() const,
              bool (v1::FindObjectRequest::*value)() const) const {
    return !(episode_.request().*has)() || (episode_.request().*value)();
  }

  EpisodeDeps deps_;
  EpisodeConfig config_;
  std::function<void(const v1::Episode&)> publish_;
  std::function<void(const v1::EpisodeEvent&)> live_;
  const std::atomic<bool>& cancelled_;
  v1::Episode episode_;
  search::SearchSpec spec_;
  search::DistanceOracle distances_;
  std::vector<Instance> instances_;
  // The belief from reasoning before calibration (what a calibration sample keeps).
  std::vector<search::Candidate> raw_belief_;
  search::SearchCosts costs_;
  search::TimeObservations times_seen_;
  search::EtaCorrection eta_correction_;
  // The search's first ETA (before the correction) and when it was made: what the episode's
  // EtaRecord compares with how long it then took.
  std::optional<search::SecondsLeft> first_eta_;
  absl::Time first_eta_at_;
  // The episode's looks priced by the time model so far (search::VisitSeconds), and with the
  // metres walked, both at the first ETA: what a robot priced by the model took after it.
  double priced_looks_s_ = 0;
  double first_eta_walked_m_ = 0, first_eta_looks_s_ = 0;
  absl::Time found_at_;
  bool returning_ = false;
  ServicePlanner planner_{this};
  std::unique_ptr<search::SearchPolicy> policy_;
  std::optional<v1::PlanSearchRequest> room_inputs_;
  double start_distance_ = 0;
  absl::Time started_;
  std::string budget_note_;
  double progress_ = 0;
  int stop_count_ = 0;
  int skipped_ = 0;
  // Which stops were searched and which not, and why: what a NOT_FOUND must rest on.
  search::SearchEvidence evidence_;
  std::string here_;
  CurrentStop stop_;
  std::optional<Find> found_;
  // Target candidates a second look rejected, this episode; and how many at the current stop.
  search::RejectedPlaces rejected_;
  int rejections_at_stop_ = 0;
  MapView view_;
  std::string outcome_;
};

}  // namespace losae::orchestrator

#endif  // LOSAE_SERVICES_ORCHESTRATOR_CORE_EPISODE_RUNNER_H_
