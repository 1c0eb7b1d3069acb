// One FindObject episode as an explicit state machine:
// REASONING → PLANNING → NAVIGATING ⇄ SCANNING → APPROACHING → GRASPING → RETURNING, ending in
// SUCCEEDED, NOT_FOUND (the give-up rule), FAILED (with the reason) or CANCELLED. Every step is an
// event on the episode record, which is saved as it grows.
#ifndef LOSAE_SERVICES_ORCHESTRATOR_CORE_EPISODE_RUNNER_H_
#define LOSAE_SERVICES_ORCHESTRATOR_CORE_EPISODE_RUNNER_H_

#include <atomic>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "absl/time/time.h"
#include "losae/v1/orchestrator.pb.h"
#include "services/orchestrator/core/clients.h"
#include "services/orchestrator/core/object_memory.h"
#include "services/orchestrator/core/robot_session.h"

namespace losae::orchestrator {

struct EpisodeConfig {
  double min_confidence = 0.8;  // the paper's threshold
  double stop_mass = 0.95;
  // Re-planning: an empty stop keeps this share of its probability (the detector's miss rate).
  double miss_rate = 0.1;
  // The robot ends this far from the target when it walks up to it (within the paper's ε = 0.5 m).
  double approach_standoff_m = 0.4;
  // Where a target was last found weighs in with this share, halving every half-life.
  double found_prior_weight = 0.6;
  // The heuristic planner's budget for each plan and re-plan; 0: the planning service's default.
  int plan_budget_ms = 0;
  absl::Duration found_prior_half_life = absl::Hours(24);
  // Extra camera yaws around each remembered object at a stop.
  std::vector<double> scan_yaw_offsets = {0.0, -0.4, 0.4};
  // When the target is not in sight from the waypoint: views from either side of the remembered
  // object, this far from it and this far round (radians) from the waypoint's line of sight.
  double side_view_distance_m = 0.9;
  double side_view_angle = 1.1;
  // When the side views are taken: "second_pass" (every stop is first searched from its waypoint;
  // only if the target was not seen anywhere are the searched stops visited again for side views),
  // "every_stop" (right after the waypoint's looks at each stop) or "never".
  std::string side_views = "second_pass";

  absl::Status Validate() const;
};

std::vector<std::string> MethodNames();

// Whether the method's objective weighs each stop by its probability (so a re-plan may mix
// searched stops, with what the detector might have missed there, into unsearched ones).
bool ObjectiveWeighsRevisits(const std::string& method);

// second_pass | every_stop | never (EpisodeConfig::side_views).
bool IsSideViewPolicy(const std::string& policy);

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
  // watchers. `cancelled` is polled between steps.
  EpisodeRunner(EpisodeDeps deps, EpisodeConfig config,
                std::function<void(const v1::Episode&)> publish, const std::atomic<bool>& cancelled)
      : deps_(deps),
        config_(std::move(config)),
        publish_(std::move(publish)),
        cancelled_(cancelled) {}

  // `episode` has its id, request and start time; returns it finished.
  v1::Episode Run(v1::Episode episode);

 private:
  struct Instance {
    MemoryObject object;
    double probability = 0;
  };
  void Emit(v1::EpisodeState state, const std::string& message,
            const std::function<void(v1::EpisodeEvent*)>& details = nullptr);
  v1::Episode Finish(v1::EpisodeState state, const std::string& message,
                     const std::string& reason = "");
  bool Reason(const std::vector<MemoryObject>& objects);
  bool Plan(const std::string& from, const std::map<std::string, double>& mass);
  // Scans a stop for the target; returns the detection (with a map position) when seen.
  struct ScanMode {
    bool from_waypoint = true;  // look at the remembered objects from where the robot stands
    bool side_views = false;    // and from beside them
  };
  std::optional<v1::Detection> Scan(const std::string& waypoint, ScanMode mode,
                                    v1::StopResult* result, v1::DetectRequest* capture);
  double Walked() const { return deps_.robot->distance_walked() - start_distance_; }

  EpisodeDeps deps_;
  EpisodeConfig config_;
  std::function<void(const v1::Episode&)> publish_;
  const std::atomic<bool>& cancelled_;
  v1::Episode episode_;
  std::vector<Instance> instances_;
  v1::PlanSearchResponse plan_;
  double start_distance_ = 0;
  double progress_ = 0;
  int stop_index_ = 0;
  int stop_count_ = 0;
};

}  // namespace losae::orchestrator

#endif  // LOSAE_SERVICES_ORCHESTRATOR_CORE_EPISODE_RUNNER_H_
