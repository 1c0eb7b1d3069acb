// One fleet search, from the request to its outcome: the belief over the shared map, a split
// between the robots that answer, each robot's part run by its own orchestrator, and what
// follows a find (the others cancelled), a robot done with its share — or taking second looks
// while another robot has likelier places left — or one dropped out (what nobody has searched
// split again between those left, a robot amid a stop's looks called away once they end), and
// a second look at what a robot called away searched once, before NOT_FOUND.
#ifndef LOSAE_SERVICES_FLEET_CORE_FLEET_SEARCH_H_
#define LOSAE_SERVICES_FLEET_CORE_FLEET_SEARCH_H_

#include <atomic>
#include <condition_variable>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "absl/status/status.h"
#include "absl/time/time.h"
#include "common/search/time_left.h"
#include "common/world/graph.h"
#include "losae/v1/orchestrator.pb.h"
#include "services/fleet/core/fleet_clients.h"
#include "services/fleet/core/fleet_split.h"
#include "services/orchestrator/core/clients.h"

namespace losae::fleet {

struct FleetMember {
  std::string name;
  std::string address;  // for ListRobots; never in a message to a client
  RobotOrchestrator* orchestrator = nullptr;  // not owned
};

struct FleetSearchConfig {
  // The time model the split prices a robot's stops with when its orchestrator reports none
  // (GetRobotStatus.time_model: the robot's learned one); its miss_rate weighs second looks.
  search::TimeModel time;
  // At most this many splits per search (the first, then one per robot done or dropped out).
  int max_rounds = 16;
  // A robot done with its share while others search: what they have left is split again when it
  // is at least this many waypoints (fewer: not worth stopping them for).
  int resplit_min_waypoints = 2;

  absl::Status Validate() const;
};

bool FoundState(v1::EpisodeState state);
// GetRobotStatus of every one of `robots` at once (`connect`: taking those not taken yet).
std::vector<absl::StatusOr<v1::GetRobotStatusResponse>> AskStatus(
    const std::vector<RobotOrchestrator*>& robots, bool connect);
// The farm's map as the orchestrators give it (GetFarm).
absl::StatusOr<world::WaypointGraph> GraphOf(const v1::WaypointGraph& map);
// Why a robot that answered GetRobotStatus cannot search or explore now (an error, not
// connected, estopped, a lease problem, not localized on `graph`); empty when it can.
std::string UnfitToSearch(const v1::GetRobotStatusResponse& status, const world::WaypointGraph& graph);
// How each robot prices its work, from what it says (GetRobotStatus): its own pace once it has
// walked or looked (learned); for a robot with no work behind it, the mean pace of those that
// have, if any (the fleet's robots are alike, and the documented defaults can be far from how
// they go: a new robot joining, a simulator at another speed). When none has, each its own
// (its orchestrator's defaults). A robot whose orchestrator says nothing (older than the field)
// or a pace the split cannot price with counts as one with no work behind it, and is unset when
// none has (the split's defaults price it).
std::vector<std::optional<RobotPace>> PacesOf(
    const std::vector<const v1::GetRobotStatusResponse*>& statuses);

class FleetSearch {
 public:
  // `publish` gets the fleet episode after every change (from the search's threads, one at a
  // time).
  FleetSearch(std::vector<FleetMember> robots, orchestrator::ReasoningClient* reasoning,
              FleetSearchConfig config, std::function<void(const v1::Episode&)> publish);
  ~FleetSearch();
  FleetSearch(const FleetSearch&) = delete;
  FleetSearch& operator=(const FleetSearch&) = delete;

  // Runs the search to its end; `episode` has its id, request (the resolved target) and start.
  v1::Episode Run(v1::Episode episode);
  // From any thread: the parts are cancelled and the search ends CANCELLED.
  void Cancel();
  // Which of the fleet's robots runs which orchestrator episode now.
  std::map<std::string, std::string> RunningParts();

 private:
  struct Part {
    size_t robot = 0;
    int index = 0;  // in episode_.parts
    std::vector<std::string> share;
    std::string episode_id;
    v1::EpisodeState state = v1::EPISODE_STATE_UNSPECIFIED;
    bool found = false;
    bool done = false;
    bool cancel_sent = false;
    absl::Status stream;
    std::vector<v1::StopResult> stops;  // from its events
    // The place of its share it is walking back to for a second look (the current_waypoint_id
    // of its NAVIGATING events, once searched); empty while it walks to first looks.
    std::string second_look_at;
    std::optional<v1::Episode> record;   // its orchestrator's, once it ended
    StreamAbort abort;
    std::thread thread;

    // The places of its share it has not searched (yet).
    std::set<std::string> LeftOfShare() const {
      std::set<std::string> left(share.begin(), share.end());
      for (const v1::StopResult& stop : stops) left.erase(stop.waypoint_id());
      return left;
    }
  };
  struct Belief {
    std::map<std::string, double> by_waypoint;
    std::map<std::string, int> objects;
  };

  void Emit(v1::EpisodeState state, const std::string& message);
  void PublishLocked();
  v1::Episode Finish(v1::EpisodeState state, v1::EndReason reason, const std::string& message,
                     const std::string& failure = "");
  absl::StatusOr<Belief> Reason(v1::GetFarmResponse* farm);
  void Launch(const std::vector<std::pair<size_t, std::vector<std::string>>>& shares, int round);
  void RunPart(Part* part);
  void OnPartEvent(Part* part, v1::EpisodeEvent event);
  // Waits until the round's parts are all done, cancelling as the outcomes ask.
  void Supervise();
  void CancelParts(const std::vector<Part*>& parts);
  // Takes in what the round's parts did; the finder's part, if one found the target.
  std::optional<std::pair<size_t, std::optional<v1::Episode>>> CloseRound();
  v1::Episode FinishFound(size_t robot, const std::optional<v1::Episode>& record);
  // The finder's part ended CANCELLED by the fleet's own call-away, after its robot saw the
  // target (not by the tablet's cancel).
  bool SentAwayFromItsFind(const std::pair<size_t, std::optional<v1::Episode>>& finder);
  // Where the robots not dropped stand, taking those not taken yet; the others dropped.
  std::vector<size_t> Standing(const world::WaypointGraph& graph);
  std::vector<std::string> Unsearched() const;

  std::vector<FleetMember> robots_;
  orchestrator::ReasoningClient* reasoning_;
  const FleetSearchConfig config_;
  std::function<void(const v1::Episode&)> publish_;

  std::mutex mu_;
  std::condition_variable changed_;
  v1::Episode episode_;
  bool cancelled_ = false;
  std::vector<std::unique_ptr<Part>> parts_;  // this round's
  std::vector<std::string> coverage_;         // what the search must have searched
  std::map<std::string, double> probability_;  // the belief over the waypoints
  std::set<std::string> searched_;            // by some robot
  std::map<std::string, int> visits_;         // waypoint → the rounds whose parts searched it
  // Done with: in the share of a part that ended NOT_FOUND (its robot searched each place and
  // took the second looks it judged worth their time), or that no robot could reach.
  std::set<std::string> settled_;
  std::map<size_t, std::string> dropped_;     // robot → why it left the search
  std::map<size_t, std::string> standing_;    // robot → its waypoint
  std::map<size_t, std::optional<RobotPace>> pace_;  // robot → how it prices its work
};

}  // namespace losae::fleet

#endif  // LOSAE_SERVICES_FLEET_CORE_FLEET_SEARCH_H_
