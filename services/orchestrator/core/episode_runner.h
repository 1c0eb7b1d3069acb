// One FindObject episode as an explicit state machine, one handler per state returning the next:
// REASONING → PLANNING → NAVIGATING ⇄ SCANNING → APPROACHING → GRASPING → RETURNING, ending in
// SUCCEEDED, NOT_FOUND (the give-up rule), FAILED (with the reason) or CANCELLED. Which stop comes
// next, what an empty stop does and when to give up is the search policy's (common/search), the
// same one the offline evaluator walks; the runner only does the robot-facing steps. Every step is
// an event on the episode record, which is saved as it grows.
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
#include "common/search/search_policy.h"
#include "losae/v1/orchestrator.pb.h"
#include "services/orchestrator/core/clients.h"
#include "services/orchestrator/core/object_memory.h"
#include "services/orchestrator/core/robot_session.h"

namespace losae::orchestrator {

struct EpisodeConfig {
  double min_confidence = 0.8;  // the paper's threshold
  double stop_mass = 0.95;
  // The detector's miss rate: an empty stop keeps this share of its probability on a re-plan, and
  // the default search plans with it.
  double miss_rate = 0.1;
  // The default search's time model (planning's PlanParams): walking speed and a stop's scan.
  double walk_speed_mps = 1.0;
  double scan_seconds_per_stop = 4.0;
  double scan_seconds_per_object = 6.0;
  // Perception answering no frame at this many stops in a row fails the episode (each such stop
  // is skipped, not counted as searched, and the episode marked degraded).
  int perception_outage_stops = 2;
  // The front of the robot ends this far from the target when it walks up to it (within the
  // paper's ε = 0.5 m, close enough to grasp; the body centre is half a body length farther).
  double approach_standoff_m = 0.4;
  // Where a target was last found weighs in with this share, halving every half-life.
  double found_prior_weight = 0.6;
  // The heuristic planner's budget for each plan and re-plan; 0: the planning service's default.
  int plan_budget_ms = 0;
  absl::Duration found_prior_half_life = absl::Hours(24);
  // Extra camera yaws around each remembered object at a stop.
  std::vector<double> scan_yaw_offsets = {0.0, -0.4, 0.4};
  // The heights things are put at (the ground, a table), ascending: a remembered object no higher
  // than the last is looked at at each (measured in the simulator: a bucket on the ground by a tub
  // on a stand, and bags on a table by a crate on the ground, fell outside a view aimed at the
  // remembered object).
  std::vector<double> scan_aim_heights_m = {0.2, 0.9};
  // Besides those looks, two with the hand moved this far to either side of the line of sight,
  // at scan_parallax_height_m, aimed at the object's own height: a thing right behind an object
  // of its height shows from beside it (measured in the simulator on two development farms:
  // apples 0.3-0.35 m behind a basket on a table, unseen from the waypoint, read at 0.96 and 0.91
  // from 0.5 m to one side with the hand 1.2 m high; from 0.3 m, or 0.4 m, one of them was not).
  // Lower than the scan's 1.5 m, the hand stays within reach of Spot's arm (0.98 m) that far to
  // the side. 0: none.
  double scan_parallax_m = 0.5;
  double scan_parallax_height_m = 1.2;
  // The paper's scan: the robot walks to within this distance (body centre to object) of each
  // remembered object farther than that before looking at it from above (its front then 0.25 m
  // from the object at 0.8 m). 0, the default: every object is looked at from the waypoint. Off by
  // measurement (sim, --scan_within_m=0.8 against 0): on a development farm it raised first-pass
  // detection from 0.86 to 1.00 (apples 0.35 m behind a basket on a table, unseen from 1.15 m);
  // on four farms generated afterwards (seed 90523, 64 episodes) it caught no further target and
  // its walks cut SPL by 0.02-0.06 on each.
  double scan_within_m = 0;
  // When the target is not in sight from the waypoint: views from either side of the remembered
  // object, this far from it and this far round (radians) from the waypoint's line of sight.
  double side_view_distance_m = search::kSideViewDistanceM;
  double side_view_angle = search::kSideViewAngle;
  // When the side views are taken: "second_pass" (every stop is first searched from its waypoint;
  // only if the target was not seen anywhere are the searched stops visited again for side views),
  // "when_worth_it" (as second_pass, but at once at a stop where the expected time they save is
  // more than they cost: search::SideViews), "every_stop" (right after the waypoint's looks at
  // each stop) or "never". when_worth_it is the default by measurement (sim, 10 farms, 344
  // episodes): on farms whose targets hide behind remembered objects it raised the first-pass
  // detection rate from 0.88 to 1.00 (yards) and 0.88 to 0.91 (strip) and cut the distance walked
  // by 24 % and 9 %; where nothing hides it cost at most 2.5 m an episode.
  std::string side_views = "when_worth_it";
  // The picture of the find: a JPEG crop around the target's detection, at most this many bytes,
  // in the event that reports the find and in Episode.found_image (and, when a grasp fails, the
  // view before it in Episode.grasp_image). 0: none.
  int found_image_max_bytes = 64 * 1024;
  // While the robot walks, a live event (pose, route left, seconds left) at most this often.
  absl::Duration live_event_period = absl::Milliseconds(200);

  absl::Status Validate() const;
};

// The search methods FindObject accepts: the planning objectives (planning::ObjectiveNames()).
std::vector<std::string> MethodNames();


// What the runner needs from the outside; not owned.
struct EpisodeDeps {
  RobotSession* robot;
  ReasoningClient* reasoning;
  PlanningClient* planning;
  PerceptionClient* perception;
  ObjectMemory* memory;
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
        cancelled_(cancelled) {}

  // `episode` has its id, request and start time; returns it finished.
  v1::Episode Run(v1::Episode episode);

 private:
  enum class Step { kReason, kPlan, kNavigate, kScan, kApproach, kGrasp, kReturn, kDone };
  struct Instance {
    MemoryObject object;
    double probability = 0;
  };
  // The search policy plans through the planning service; every plan is kept on the episode.
  class ServicePlanner final : public search::StopPlanner {
   public:
    explicit ServicePlanner(EpisodeRunner* runner) : runner_(runner) {}
    absl::StatusOr<std::vector<search::OrderedStop>> Plan(const search::PlanInput& input) override;

   private:
    EpisodeRunner* runner_;
  };
  struct ScanMode {
    bool from_waypoint = true;  // look at the remembered objects from where the robot stands
    bool side_views = false;    // and from beside them
  };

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
  // FAILED when the robot cannot move any more (estopped, lease lost for good, motors off), with
  // that as the reason; nullopt for a failure the search can go on after.
  std::optional<Step> EndIfRobotStopped(const absl::Status& status);
  // The stop is over (searched or skipped): its odometer and clock, and onto the episode.
  void CloseStop();

  void Emit(v1::EpisodeState state, const std::string& message,
            const std::function<void(v1::EpisodeEvent*)>& details = nullptr);
  // The live map data of an event: pose, current stop, route and stops ahead, seconds left.
  void AddMapData(v1::EpisodeEvent* event);
  // Walks to `waypoint` (a stop, or the start on the way back), with live events on the way.
  absl::Status WalkTo(const std::string& waypoint);
  void EmitLive(const WalkProgress& progress);
  // The time model the default search plans with.
  search::TimeModel Model() const;
  double SecondsLeft();
  // Geodesic distance on the robot's map; 0 when a waypoint is unknown or unreachable.
  double MapDistance(const std::string& from, const std::string& to);
  std::vector<std::string> MapRoute(const std::string& from, const std::string& to);
  const world::ShortestPaths* PathsFrom(const std::string& waypoint);
  bool ReturnWanted() const {
    return Wanted(&v1::FindObjectRequest::has_return_to_start,
                  &v1::FindObjectRequest::return_to_start);
  }
  absl::StatusOr<std::vector<search::OrderedStop>> PlanWithService(const search::PlanInput& input);
  // Room Search's inputs (room probabilities, similarity per waypoint), asked for once.
  void AddRoomSearchInputs(v1::PlanSearchRequest* request);
  // Scans a stop for the target; returns the detection (with a map position) when seen.
  std::optional<v1::Detection> Scan(const std::string& waypoint, ScanMode mode,
                                    v1::StopResult* result, v1::DetectRequest* capture);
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
  std::vector<Instance> instances_;
  ServicePlanner planner_{this};
  std::unique_ptr<search::SearchPolicy> policy_;
  std::optional<v1::PlanSearchRequest> room_inputs_;
  double start_distance_ = 0;
  double progress_ = 0;
  int stop_index_ = 0;
  int stop_count_ = 0;
  int skipped_ = 0;
  std::string here_;
  // The stop being searched, and what was found.
  search::Visit visit_;
  v1::StopResult stop_;
  absl::Time stop_started_;
  std::optional<v1::Detection> found_;
  v1::DetectRequest found_view_;
  // Set when a look at a stop failed because the robot cannot move any more.
  absl::Status robot_stopped_;
  // Whether the last scan's frames all went unanswered, and at how many stops in a row.
  bool perception_unanswered_ = false;
  int perception_outages_ = 0;
  // The live map data: the stop walked to or searched (the start on the way back); whether it is
  // still to be searched; what is left of the walk to it; the objects looked at there.
  std::string current_;
  bool current_unsearched_ = false;
  std::vector<std::string> route_ahead_;
  std::optional<double> walk_left_m_;
  double walk_length_m_ = 0;
  std::vector<const Instance*> looking_at_;
  std::map<int, world::ShortestPaths> paths_from_;
  std::string found_waypoint_;
  geometry::Vec3 found_position_{};
  std::string outcome_;
};

}  // namespace losae::orchestrator

#endif  // LOSAE_SERVICES_ORCHESTRATOR_CORE_EPISODE_RUNNER_H_
