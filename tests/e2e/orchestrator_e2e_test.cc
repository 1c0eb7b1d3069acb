// The whole stack on loopback — losae-spot-sim (time scale 0) on the tiny farm, planning,
// reasoning (offline), perception (aruco, the world as label map) and the orchestrator — driven
// through the SearchOrchestrator API as the tablet would.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "bosdyn/api/auth.grpc.pb.h"
#include "bosdyn/api/lease.grpc.pb.h"
#include "common/world/world.h"
#include "gmock/gmock.h"
#include "google/rpc/error_details.pb.h"
#include "google/protobuf/util/time_util.h"
#include "grpcpp/client_context.h"
#include "grpcpp/create_channel.h"
#include "grpcpp/security/credentials.h"
#include "gtest/gtest.h"
#include "losae/v1/orchestrator.grpc.pb.h"
#include "losae/v1/perception.grpc.pb.h"
#include "losae/v1/planning.grpc.pb.h"
#include "losae/v1/reasoning.grpc.pb.h"
#include "losae/v1/sim_control.grpc.pb.h"
#include "opencv2/imgcodecs.hpp"
#include "opencv2/imgproc.hpp"
#include "tests/testing/error_details.h"
#include "tests/testing/subprocess.h"
#include "tests/testing/timing.h"

namespace losae {
namespace {

using google::protobuf::util::TimeUtil;

using ::testing::HasSubstr;

const std::string kWorld = LOSAE_SOURCE_DIR "/tools/worlds/tiny.json";

class StackTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(::testing::TempDir() + "/e2e-" + std::to_string(getpid()));
    std::system(("mkdir -p " + *dir_).c_str());
    std::ofstream(*dir_ + "/robot-password") << "e2e-secret\n";
    sim_ = Start(LOSAE_SPOT_SIM, {"--world=" + kWorld, "--start=d", "--username=op",
                                  "--password_file=" + *dir_ + "/robot-password", "--sim_control"});
    planning_ = Start(LOSAE_PLANNING, {});
    reasoning_ = Start(LOSAE_REASONING, {});
    perception_ = Start(LOSAE_PERCEPTION, {"--label_map=" + kWorld});
    StartOrchestrator();
    sim_stub_ = v1::SimControl::NewStub(
                    grpc::CreateChannel(sim_->address(), grpc::InsecureChannelCredentials()))
                    .release();
  }
  static void TearDownTestSuite() {
    delete orchestrator_;
    delete perception_;
    delete reasoning_;
    delete planning_;
    delete sim_;
    delete sim_stub_;
    delete stub_;
    // The services are stopped: their store and password file go with the folder.
    std::filesystem::remove_all(*dir_);
    delete dir_;
    dir_ = nullptr;
  }

  static testing::RunningService* Start(const std::string& binary,
                                        const std::vector<std::string>& args) {
    absl::StatusOr<testing::RunningService> service =
        testing::StartService(binary, args, absl::Seconds(60));
    EXPECT_TRUE(service.ok()) << binary << ": " << service.status();
    return service.ok() ? new testing::RunningService(*std::move(service)) : nullptr;
  }
  // A service that was killed, started again on its port (the orchestrator's channels point there).
  static void Restart(testing::RunningService*& service, const std::string& binary,
                      std::vector<std::string> args) {
    args.push_back("--port=" + std::to_string(service->port));
    delete service;
    service = Start(binary, args);
  }
  // `extra`: flags on top of the tests' own (which a later flag overrides).
  static void StartOrchestrator(const std::vector<std::string>& extra = {}) {
    delete stub_;
    stub_ = nullptr;
    delete orchestrator_;  // a stopped or killed one
    orchestrator_ = nullptr;
    std::vector<std::string> args = {
        "--robot_addr=" + sim_->address(), "--robot_username=op",
        "--robot_password_file=" + *dir_ + "/robot-password",
        "--reasoning_addr=" + reasoning_->address(), "--planning_addr=" + planning_->address(),
        "--perception_addr=" + perception_->address(), "--db=" + *dir_ + "/orchestrator.db",
        // Each test's episodes stand alone: nothing learned from the tests before it (where
        // targets were found, the farm's calibration, the instant simulator's pace, what their
        // looks saw: the memory is the exploration's but in Q, which turns that on).
        "--episode_deadline=60s", "--found_prior_weight=0", "--learn_calibration=false",
        "--learn_times=false", "--update_memory=false"};
    args.insert(args.end(), extra.begin(), extra.end());
    orchestrator_ = Start(LOSAE_ORCHESTRATOR, args);
    ASSERT_NE(orchestrator_, nullptr);
    stub_ = v1::SearchOrchestrator::NewStub(
                grpc::CreateChannel(orchestrator_->address(), grpc::InsecureChannelCredentials()))
                .release();
  }

  static std::unique_ptr<grpc::ClientContext> Context(
      absl::Duration deadline = absl::Seconds(120)) {
    auto context = std::make_unique<grpc::ClientContext>();
    context->set_deadline(absl::ToChronoTime(absl::Now() + deadline));
    return context;
  }

  static grpc::Status Explore(std::vector<v1::ExploreEvent>* events = nullptr,
                              const v1::ExploreRequest& request = {}) {
    auto context = Context();
    auto reader = stub_->Explore(context.get(), request);
    v1::ExploreEvent event;
    while (reader->Read(&event)) {
      if (events != nullptr) events->push_back(event);
    }
    return reader->Finish();
  }

  // The memory's objects of one label.
  static v1::ListObjectsResponse Remembered(const std::string& label) {
    auto context = Context();
    v1::ListObjectsRequest request;
    request.set_label(label);
    v1::ListObjectsResponse response;
    EXPECT_TRUE(stub_->ListObjects(context.get(), request, &response).ok());
    return response;
  }

  struct Run {
    grpc::Status status;
    std::vector<v1::EpisodeEvent> events;
    v1::Episode episode;
  };
  static Run Find(v1::FindObjectRequest request) {
    Run run;
    auto context = Context();
    auto reader = stub_->FindObject(context.get(), request);
    v1::EpisodeEvent event;
    while (reader->Read(&event)) run.events.push_back(event);
    run.status = reader->Finish();
    if (!run.events.empty()) run.episode = GetEpisode(run.events.back().episode_id());
    return run;
  }
  static v1::Episode GetEpisode(const std::string& id) {
    auto context = Context();
    v1::GetEpisodeRequest request;
    request.set_episode_id(id);
    v1::Episode episode;
    EXPECT_TRUE(stub_->GetEpisode(context.get(), request, &episode).ok());
    return episode;
  }
  static v1::GetGroundTruthResponse Truth() {
    auto context = Context();
    v1::GetGroundTruthResponse truth;
    EXPECT_TRUE(sim_stub_->GetGroundTruth(context.get(), {}, &truth).ok());
    return truth;
  }
  static void Place(const std::string& label, double x, double y, double z,
                    const std::string& waypoint, int marker) {
    auto context = Context();
    v1::PlaceObjectRequest request;
    request.set_label(label);
    request.mutable_position()->set_x(x);
    request.mutable_position()->set_y(y);
    request.mutable_position()->set_z(z);
    request.set_waypoint_id(waypoint);
    request.set_marker_id(marker);
    v1::PlaceObjectResponse response;
    ASSERT_TRUE(sim_stub_->PlaceObject(context.get(), request, &response).ok());
  }
  static void Remove(const std::string& label) {
    auto context = Context();
    v1::RemoveObjectRequest request;
    request.set_label(label);
    v1::RemoveObjectResponse response;
    ASSERT_TRUE(sim_stub_->RemoveObject(context.get(), request, &response).ok());
  }
  // Simulated motion's time scale: 0 instant, 1 real time.
  static grpc::Status SetTimeScale(double time_scale) {
    auto context = Context();
    v1::SetTimeScaleRequest request;
    request.set_time_scale(time_scale);
    v1::SetTimeScaleResponse response;
    return sim_stub_->SetTimeScale(context.get(), request, &response);
  }
  static grpc::Status SetFaults(const v1::SetFaultsRequest& faults) {
    auto context = Context();
    v1::SetFaultsResponse response;
    return sim_stub_->SetFaults(context.get(), faults, &response);
  }
  static void SetFaults(double navigation_failure_rate, int latency_ms) {
    v1::SetFaultsRequest request;
    request.set_navigation_failure_rate(navigation_failure_rate);
    request.set_added_latency_ms(latency_ms);
    ASSERT_TRUE(SetFaults(request).ok());
  }
  static v1::FindObjectRequest Quick(const std::string& target, const std::string& method = "") {
    v1::FindObjectRequest request;
    request.set_target_label(target);
    request.set_method(method);
    request.set_approach(false);
    request.set_grasp(false);
    request.set_return_to_start(false);
    return request;
  }

  // Runs a search and does `act` once, when the robot is first on its way to a stop (or first in
  // `when`).
  static Run FindActingOnTheWay(const v1::FindObjectRequest& request,
                                const std::function<void()>& act,
                                v1::EpisodeState when = v1::EPISODE_STATE_NAVIGATING) {
    Run run;
    auto context = Context();
    auto reader = stub_->FindObject(context.get(), request);
    v1::EpisodeEvent event;
    bool acted = false;
    while (reader->Read(&event)) {
      run.events.push_back(event);
      if (!acted && event.state() == when) {
        act();
        acted = true;
      }
    }
    run.status = reader->Finish();
    EXPECT_TRUE(acted);
    if (!run.events.empty()) run.episode = GetEpisode(run.events.back().episode_id());
    return run;
  }
  static Run FindWithFaultOnTheWay(const v1::FindObjectRequest& request,
                                   const v1::SetFaultsRequest& fault) {
    return FindActingOnTheWay(request, [&] {
      auto fault_context = Context();
      v1::SetFaultsResponse response;
      EXPECT_TRUE(sim_stub_->SetFaults(fault_context.get(), fault, &response).ok());
    });
  }

  static std::string* dir_;
  static testing::RunningService *sim_, *planning_, *reasoning_, *perception_, *orchestrator_;
  static v1::SearchOrchestrator::Stub* stub_;
  static v1::SimControl::Stub* sim_stub_;
};

std::string* StackTest::dir_ = nullptr;
testing::RunningService* StackTest::sim_ = nullptr;
testing::RunningService* StackTest::planning_ = nullptr;
testing::RunningService* StackTest::reasoning_ = nullptr;
testing::RunningService* StackTest::perception_ = nullptr;
testing::RunningService* StackTest::orchestrator_ = nullptr;
v1::SearchOrchestrator::Stub* StackTest::stub_ = nullptr;
v1::SimControl::Stub* StackTest::sim_stub_ = nullptr;

// The tests build on each other in this order: empty memory, exploration, searches, faults.
TEST_F(StackTest, A_SearchingBeforeExploringAsksToExploreFirst) {
  const Run run = Find(Quick("nails"));
  EXPECT_EQ(run.status.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_THAT(run.status.error_message(), HasSubstr("explore first"));
}

TEST_F(StackTest, B_ExploreRemembersEveryObjectOnce) {
  std::vector<v1::ExploreEvent> events;
  const grpc::Status status = Explore(&events);
  ASSERT_TRUE(status.ok()) << status.error_message();
  ASSERT_FALSE(events.empty());
  EXPECT_TRUE(events.back().done());
  EXPECT_EQ(events.front().waypoint_count(), 5);
  auto context = Context();
  v1::ListObjectsResponse memory;
  ASSERT_TRUE(stub_->ListObjects(context.get(), {}, &memory).ok());
  const v1::GetGroundTruthResponse truth = Truth();
  ASSERT_EQ(memory.objects_size(), truth.objects_size());
  for (const v1::SimObject& placed : truth.objects()) {
    bool matched = false;
    for (const v1::SeenObject& seen : memory.objects()) {
      if (seen.label() != placed.label() || seen.waypoint_id() != placed.waypoint_id()) continue;
      // A box 15 cm on a side, positioned at the middle of its bottom: compare with its centre.
      const double d = std::sqrt(std::pow(seen.position().x() - placed.position().x(), 2) +
                                 std::pow(seen.position().y() - placed.position().y(), 2) +
                                 std::pow(seen.position().z() - placed.position().z() - 0.075, 2));
      if (d < 0.10) matched = true;
    }
    EXPECT_TRUE(matched) << placed.label() << " at " << placed.waypoint_id();
  }
  // Exploring again finds the same objects: no duplicates.
  const grpc::Status again_status = Explore();
  ASSERT_TRUE(again_status.ok()) << again_status.error_message();
  v1::ListObjectsResponse again;
  auto context2 = Context();
  ASSERT_TRUE(stub_->ListObjects(context2.get(), {}, &again).ok());
  EXPECT_EQ(again.objects_size(), memory.objects_size());
  EXPECT_EQ(Remembered("hammer").objects_size(), 2);  // two instances, kept apart

  // A refresh of what was not swept within an hour: every waypoint was, nothing is walked.
  v1::ExploreRequest stale;
  stale.mutable_stale_after()->set_seconds(3600);
  std::vector<v1::ExploreEvent> refresh;
  const double odometer = Truth().odometer();
  ASSERT_TRUE(Explore(&refresh, stale).ok());
  ASSERT_EQ(refresh.size(), 1u);
  EXPECT_TRUE(refresh[0].done());
  EXPECT_EQ(refresh[0].fresh_waypoint_ids_size(), 5);
  EXPECT_THAT(refresh[0].message(), HasSubstr("nothing to refresh"));
  EXPECT_DOUBLE_EQ(Truth().odometer(), odometer);
  // Of the waypoints named, those not swept within no time at all: each of them, only them (the
  // one the robot stands at: the tests after this one start where the full exploration ended).
  const std::string here = Truth().robot_waypoint_id();
  ASSERT_FALSE(here.empty());
  stale.mutable_stale_after()->set_seconds(0);
  stale.add_waypoint_ids(here);
  refresh.clear();
  ASSERT_TRUE(Explore(&refresh, stale).ok());
  ASSERT_FALSE(refresh.empty());
  EXPECT_EQ(refresh.front().waypoint_count(), 1);
  EXPECT_EQ(refresh.front().waypoint_id(), here);
  EXPECT_TRUE(refresh.back().done());
  stale.mutable_stale_after()->set_seconds(-5);
  EXPECT_EQ(Explore(nullptr, stale).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
}

TEST_F(StackTest, C_FindObjectSucceedsThroughEveryState) {
  // The tiny world's first trial: nails near the hammer at b (marker from the world's label map).
  Place("nails", 4.6, 0.7, 0.8, "b", 249);
  const double odometer_before = Truth().odometer();
  v1::FindObjectRequest request;
  request.set_target_label("nails");
  const Run run = Find(request);
  ASSERT_TRUE(run.status.ok()) << run.status.error_message();
  ASSERT_FALSE(run.events.empty());
  EXPECT_EQ(run.events.back().state(), v1::EPISODE_STATE_SUCCEEDED) << run.events.back().message();
  // Every state, in order (navigating and scanning may alternate).
  const std::vector<v1::EpisodeState> order = {
      v1::EPISODE_STATE_REASONING, v1::EPISODE_STATE_PLANNING,    v1::EPISODE_STATE_NAVIGATING,
      v1::EPISODE_STATE_SCANNING,  v1::EPISODE_STATE_APPROACHING, v1::EPISODE_STATE_GRASPING,
      v1::EPISODE_STATE_RETURNING, v1::EPISODE_STATE_SUCCEEDED};
  size_t k = 0;
  for (const v1::EpisodeEvent& e : run.events) {
    if (k < order.size() && e.state() == order[k]) ++k;
    EXPECT_EQ(e.episode_id(), run.events.front().episode_id());
  }
  EXPECT_EQ(k, order.size());
  const v1::Episode& episode = run.episode;
  EXPECT_TRUE(episode.found());
  EXPECT_TRUE(episode.grasped());
  // Grasped, carried back and put down: on the ground below the hand, in front of the robot at
  // its start waypoint, the claw empty.
  const v1::GetGroundTruthResponse truth = Truth();
  EXPECT_TRUE(episode.released());
  EXPECT_EQ(truth.held_object(), "");
  EXPECT_EQ(truth.robot_waypoint_id(), episode.start_waypoint_id());
  const auto put_down = std::find_if(truth.objects().begin(), truth.objects().end(),
                                     [](const v1::SimObject& o) { return o.label() == "nails"; });
  ASSERT_NE(put_down, truth.objects().end());
  EXPECT_EQ(put_down->position().z(), 0);
  EXPECT_NEAR(std::hypot(put_down->position().x() - truth.robot_pose().position().x(),
                         put_down->position().y() - truth.robot_pose().position().y()),
              0.6, 0.2);
  EXPECT_EQ(put_down->marker_id(), 249);
  // The distance walked is the robot's odometry (which the simulator drifts by 1 % of the distance
  // and 0.2° a metre), against the simulator's true odometer.
  const double truly_walked = truth.odometer() - odometer_before;
  EXPECT_NEAR(episode.distance_walked(), truly_walked, 0.03 * truly_walked + 0.1);
  EXPECT_GT(episode.distribution_size(), 0);
  EXPECT_GT(episode.plans_size(), 0);
  // The picture of the find: a JPEG within the budget, on the episode and on the event that
  // reported the find, and on no stop's record.
  ASSERT_GT(episode.found_image().size(), 100u);
  EXPECT_LE(episode.found_image().size(), 64u * 1024);
  EXPECT_EQ(episode.found_image().substr(0, 2), "\xff\xd8");
  int events_with_picture = 0;
  for (const v1::EpisodeEvent& e : run.events) {
    if (e.found_image().empty()) continue;
    ++events_with_picture;
    EXPECT_EQ(e.found_image(), episode.found_image());
    EXPECT_THAT(e.message(), HasSubstr("found the nails"));
  }
  EXPECT_EQ(events_with_picture, 1);
  for (const v1::StopResult& stop : episode.stops()) {
    for (const v1::Detection& d : stop.detections()) {
      EXPECT_TRUE(d.crop_jpeg().empty());
      EXPECT_TRUE(d.context_jpeg().empty());
    }
  }
  // With the frame around it: wider than the crop, at most 640 pixels, within the budget, and
  // the crop itself big enough to show the nails on a tablet (at least 160 pixels a side, as the
  // 640 x 480 hand camera allows).
  ASSERT_GT(episode.found_context_image().size(), 100u);
  const cv::Mat crop = cv::imdecode(
      std::vector<uint8_t>(episode.found_image().begin(), episode.found_image().end()),
      cv::IMREAD_COLOR);
  const cv::Mat wide = cv::imdecode(std::vector<uint8_t>(episode.found_context_image().begin(),
                                                         episode.found_context_image().end()),
                                    cv::IMREAD_COLOR);
  ASSERT_FALSE(crop.empty());
  ASSERT_FALSE(wide.empty()) << episode.found_context_image().size() << " bytes";
  EXPECT_GE(std::min(crop.cols, crop.rows), 160);
  EXPECT_GT(wide.cols, crop.cols);
  EXPECT_LE(wide.cols, 640);
  EXPECT_LE(episode.found_context_image().size(), 64u * 1024);

  // The record survives a restart of the orchestrator, unchanged.
  orchestrator_->process.Signal(SIGTERM);
  ASSERT_TRUE(orchestrator_->process.WaitExit(absl::Seconds(20)).has_value());
  StartOrchestrator();
  const v1::Episode reread = GetEpisode(episode.id());
  EXPECT_EQ(reread.SerializeAsString(), episode.SerializeAsString());
  auto context = Context();
  v1::ListEpisodesResponse list;
  ASSERT_TRUE(stub_->ListEpisodes(context.get(), {}, &list).ok());
  ASSERT_GE(list.episodes_size(), 1);
  EXPECT_EQ(list.episodes(0).id(), episode.id());
  Remove("nails");
}

// What a tablet draws, through gRPC only: the robot's pose in the map frame (the sim's odometry
// starts elsewhere and drifts), the stop and the route ahead, the objects looked at and the time
// left; with the robot walking at a tenth of real time, live events on the way.
TEST_F(StackTest, C1_EventsCarryTheLiveMapAndWalksStreamLiveEvents) {
  Place("nails", 4.6, 0.7, 0.8, "b", 249);
  ASSERT_EQ(SetTimeScale(-1).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  ASSERT_TRUE(SetTimeScale(0.1).ok());
  v1::FindObjectRequest request;
  request.set_target_label("nails");
  request.set_grasp(false);
  const Run run = Find(request);
  ASSERT_TRUE(SetTimeScale(0).ok());
  ASSERT_TRUE(run.status.ok()) << run.status.error_message();
  ASSERT_EQ(run.events.back().state(), v1::EPISODE_STATE_SUCCEEDED) << run.events.back().message();

  std::map<std::string, std::pair<double, double>> waypoint_xy;
  std::vector<const v1::EpisodeEvent*> live;
  int kept = 0;
  bool planned = false;
  for (const v1::EpisodeEvent& e : run.events) {
    for (const v1::Waypoint& w : e.route_ahead()) waypoint_xy[w.id()] = {w.x(), w.y()};
    for (const v1::Waypoint& w : e.stops_ahead()) waypoint_xy[w.id()] = {w.x(), w.y()};
    if (e.live()) {
      live.push_back(&e);
      continue;
    }
    ++kept;
    if (e.has_plan()) planned = true;
    if (!planned || e.has_plan()) continue;
    EXPECT_TRUE(e.has_seconds_left()) << e.message();
    EXPECT_TRUE(e.has_robot_pose()) << e.message();
    EXPECT_FALSE(e.current_waypoint_id().empty()) << e.message();
    if (e.state() == v1::EPISODE_STATE_SCANNING && e.looking_at_size() > 0 &&
        absl::StartsWith(e.message(), "looking for")) {
      // Arrived at the stop, in the map frame: on its waypoint.
      ASSERT_TRUE(waypoint_xy.count(e.current_waypoint_id())) << e.current_waypoint_id();
      const auto [x, y] = waypoint_xy[e.current_waypoint_id()];
      EXPECT_LT(std::hypot(e.robot_pose().x() - x, e.robot_pose().y() - y), 0.3) << e.message();
    }
  }
  EXPECT_EQ(run.events.back().seconds_left(), 0);
  EXPECT_EQ(kept, run.episode.events_size()) << "the episode keeps every event but the live ones";
  // The walks stream live events: at most 5 a second, the robot moving toward the stop.
  ASSERT_GE(live.size(), 2u);
  for (size_t i = 1; i < live.size(); ++i) {
    EXPECT_GE(TimeUtil::DurationToMilliseconds(live[i]->time() - live[i - 1]->time()), 190);
    if (live[i]->current_waypoint_id() != live[i - 1]->current_waypoint_id()) continue;
    const auto [x, y] = waypoint_xy[live[i]->current_waypoint_id()];
    const auto away = [&, x = x, y = y](const v1::EpisodeEvent* e) {
      return std::hypot(e->robot_pose().x() - x, e->robot_pose().y() - y);
    };
    EXPECT_LT(away(live[i]), away(live[i - 1]));
    EXPECT_LE(live[i]->seconds_left(), live[i - 1]->seconds_left());
  }
  Remove("nails");
}

// An image as the tablet decodes it; empty when the bytes are not one.
cv::Mat Decode(const std::string& bytes) {
  return cv::imdecode(std::vector<uint8_t>(bytes.begin(), bytes.end()), cv::IMREAD_COLOR);
}

// The tablet's pictures: the episode and the farm as PNGs of the size asked for, bounded.
TEST_F(StackTest, C2_MapPicturesOfTheEpisodeAndTheFarm) {
  Place("nails", 4.6, 0.7, 0.8, "b", 249);
  v1::FindObjectRequest find;
  find.set_target_label("nails");
  find.set_grasp(false);
  const Run run = Find(find);
  ASSERT_TRUE(run.status.ok()) << run.status.error_message();
  Remove("nails");

  v1::GetEpisodeMapRequest request;
  request.set_episode_id(run.episode.id());
  request.set_width(800);
  request.set_height(600);
  v1::GetEpisodeMapResponse episode_map;
  auto context = Context();
  grpc::Status status = stub_->GetEpisodeMap(context.get(), request, &episode_map);
  ASSERT_TRUE(status.ok()) << status.error_message();
  EXPECT_EQ(Decode(episode_map.png()).size(), cv::Size(800, 600));
  EXPECT_EQ(episode_map.width(), 800);

  v1::GetFarmMapResponse farm_map;
  context = Context();
  status = stub_->GetFarmMap(context.get(), v1::GetFarmMapRequest(), &farm_map);
  ASSERT_TRUE(status.ok()) << status.error_message();
  EXPECT_EQ(Decode(farm_map.png()).size(), cv::Size(1100, 800)) << "the default size";

  // The same farm as data, for an app that draws its own: every waypoint in the map frame with
  // its room, the edges, each room's waypoints, and the memory.
  v1::GetFarmResponse farm;
  context = Context();
  status = stub_->GetFarm(context.get(), v1::GetFarmRequest(), &farm);
  ASSERT_TRUE(status.ok()) << status.error_message();
  const absl::StatusOr<world::World> tiny = world::LoadWorldFile(kWorld);
  ASSERT_TRUE(tiny.ok()) << tiny.status();
  EXPECT_EQ(farm.map().waypoints_size(), static_cast<int>(tiny->waypoints.size()));
  EXPECT_EQ(farm.map().edges_size(), static_cast<int>(tiny->edges.size()));
  std::map<std::string, const world::Waypoint*> truth;
  for (const world::Waypoint& w : tiny->waypoints) truth[w.id] = &w;
  for (const v1::Waypoint& w : farm.map().waypoints()) {
    ASSERT_TRUE(truth.count(w.id())) << w.id();
    EXPECT_NEAR(w.x(), truth[w.id()]->x, 1e-6) << w.id();
    EXPECT_NEAR(w.y(), truth[w.id()]->y, 1e-6) << w.id();
    EXPECT_EQ(w.room(), truth[w.id()]->room) << w.id();
  }
  int in_rooms = 0;
  for (const v1::FarmRoom& room : farm.rooms()) {
    EXPECT_FALSE(room.name().empty());
    for (const std::string& id : room.waypoint_ids()) {
      ++in_rooms;
      EXPECT_EQ(truth[id]->room, room.name()) << id;
    }
  }
  EXPECT_GT(in_rooms, 0);
  auto list_context = Context();
  v1::ListObjectsResponse listed;
  ASSERT_TRUE(stub_->ListObjects(list_context.get(), v1::ListObjectsRequest(), &listed).ok());
  EXPECT_EQ(farm.objects_size(), listed.objects_size());
  EXPECT_GT(farm.objects_size(), 0);

  request.set_width(5000);
  context = Context();
  status = stub_->GetEpisodeMap(context.get(), request, &episode_map);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(status.error_message(), HasSubstr("width"));
  request.set_width(0);
  request.set_episode_id("ep-nonesuch");
  context = Context();
  EXPECT_EQ(stub_->GetEpisodeMap(context.get(), request, &episode_map).error_code(),
            grpc::StatusCode::NOT_FOUND);
}

// A failed grasp keeps the view it was tried from, for the worker to judge; the search still
// succeeds (the target was found).
TEST_F(StackTest, C3_AFailedGraspKeepsThePictureOfTheAttempt) {
  Place("nails", 4.6, 0.7, 0.8, "b", 249);
  v1::SetFaultsRequest faults;
  faults.set_grasp_success_rate(0.0);
  ASSERT_TRUE(SetFaults(faults).ok());
  v1::FindObjectRequest request;
  request.set_target_label("nails");
  const Run run = Find(request);
  faults.set_grasp_success_rate(1.0);
  ASSERT_TRUE(SetFaults(faults).ok());
  Remove("nails");
  ASSERT_TRUE(run.status.ok()) << run.status.error_message();
  const v1::Episode& episode = run.episode;
  EXPECT_EQ(episode.state(), v1::EPISODE_STATE_SUCCEEDED) << run.events.back().message();
  EXPECT_TRUE(episode.found());
  EXPECT_FALSE(episode.grasped());
  ASSERT_GT(episode.grasp_image().size(), 100u);
  EXPECT_LE(episode.grasp_image().size(), 64u * 1024);
  EXPECT_EQ(episode.grasp_image().substr(0, 2), "\xff\xd8");
}

// The coverage rule on the real stack: nails dropped by a, where nothing is remembered, so the
// scorer's belief puts nothing there (it points at the hammers of b and e). The search does not
// give up on them: once the likely places are searched in vain it looks round every waypoint,
// and finds them at a.
TEST_F(StackTest, C4_ATargetWhereTheBeliefPutsNothingIsStillFound) {
  // Behind a, away from every remembered object (b's hammer faces the other way).
  Place("nails", -1.3, -1.2, 0.0, "a", 249);
  v1::FindObjectRequest request = Quick("nails");
  request.set_use_found_prior(false);
  const Run run = Find(request);
  Remove("nails");
  ASSERT_TRUE(run.status.ok()) << run.status.error_message();
  const v1::Episode& episode = run.episode;
  ASSERT_EQ(episode.state(), v1::EPISODE_STATE_SUCCEEDED) << run.events.back().message();
  EXPECT_EQ(episode.end_reason(), v1::END_REASON_FOUND);
  // Seen looking round a, or round the start d 4.4 m away.
  EXPECT_THAT(episode.found_waypoint_id(), ::testing::AnyOf("a", "d"));
  for (const v1::ScoredObject& s : episode.distribution()) EXPECT_NE(s.waypoint_id(), "a");
  for (const v1::PlannedStop& stop : episode.plans(0).stops()) EXPECT_NE(stop.waypoint_id(), "a");
  ASSERT_GT(episode.stops_size(), 0);
  const v1::StopResult& last = episode.stops(episode.stops_size() - 1);
  EXPECT_TRUE(last.found());
  EXPECT_TRUE(last.looked_around());
  // After the plan's stops: in the coverage tail (whose probabilities are what is left of the
  // belief, given every likelier place was searched in vain).
  EXPECT_GT(last.index(), episode.plans(0).stops_size());
  // The search's own estimate came with its 90th percentile.
  bool estimated = false;
  for (const v1::EpisodeEvent& e : run.events) {
    if (!e.has_seconds_left() || e.state() == v1::EPISODE_STATE_SUCCEEDED) continue;
    estimated = true;
    EXPECT_GE(e.seconds_left_p90(), e.seconds_left());
  }
  EXPECT_TRUE(estimated);
}

TEST_F(StackTest, D_EveryMethodRuns) {
  Place("bucket", 4.4, 3.8, 0.0, "c", 248);
  for (const char* method :
       {"expected_time", "losae", "expected_distance", "room_search", "hottest_object",
        "hottest_waypoint", "object_order", "waypoint_order"}) {
    const Run run = Find(Quick("bucket", method));
    ASSERT_TRUE(run.status.ok()) << method << ": " << run.status.error_message();
    EXPECT_EQ(run.episode.state(), v1::EPISODE_STATE_SUCCEEDED)
        << method << ": " << run.events.back().message();
    EXPECT_EQ(run.episode.request().method(), method);
    EXPECT_EQ(run.episode.plans(0).objective(), method);
  }
}

TEST_F(StackTest, E_ReplanningChangesTheRouteAfterAnEmptyStop) {
  // Scripted: the bucket is nowhere, so every stop is empty. With re-planning, after each empty
  // stop its probability falls to the miss rate and the rest is planned again from there — which
  // for expected_distance brings back stops already searched (what the detector might have
  // missed), so the route changes.
  Remove("bucket");
  v1::FindObjectRequest request = Quick("bucket", "expected_distance");
  request.set_replan(true);
  request.set_side_views("every_stop");  // re-planning only: no second pass over the stops
  // Every remembered place before giving up (no looks round the other waypoints).
  request.set_coverage(v1::COVERAGE_REMEMBERED_PLACES);
  const Run run = Find(request);
  ASSERT_TRUE(run.status.ok()) << run.status.error_message();
  EXPECT_EQ(run.episode.state(), v1::EPISODE_STATE_NOT_FOUND);
  ASSERT_GE(run.episode.plans_size(), 2);
  bool changed = false;
  for (int p = 1; p < run.episode.plans_size(); ++p) {
    const v1::PlanSearchResponse& before = run.episode.plans(p - 1);
    std::vector<std::string> rest, replanned;
    for (int i = 1; i < before.stops_size(); ++i) rest.push_back(before.stops(i).waypoint_id());
    for (const v1::PlannedStop& s : run.episode.plans(p).stops())
      replanned.push_back(s.waypoint_id());
    changed = changed || rest != replanned;
  }
  EXPECT_TRUE(changed);
  // eq. 3 visits every planned stop whatever its probability: its re-plans hold only stops not yet
  // searched (no walking back to a neighbour searched a moment ago), so each stop is searched once.
  v1::FindObjectRequest eq3 = Quick("bucket", "losae");
  eq3.set_replan(true);
  eq3.set_coverage(v1::COVERAGE_REMEMBERED_PLACES);
  eq3.set_side_views("every_stop");
  const Run losae = Find(eq3);
  ASSERT_TRUE(losae.status.ok()) << losae.status.error_message();
  EXPECT_EQ(losae.episode.state(), v1::EPISODE_STATE_NOT_FOUND);
  EXPECT_GE(losae.episode.plans_size(), 2);
  std::set<std::string> searched;
  for (const v1::StopResult& stop : losae.episode.stops()) {
    EXPECT_TRUE(searched.insert(stop.waypoint_id()).second) << stop.waypoint_id() << " twice";
  }
  EXPECT_EQ(searched.size(), static_cast<size_t>(losae.episode.plans(0).stops_size()));
  // Without re-planning: one plan, every stop once, the same end.
  request.set_replan(false);
  const Run plain = Find(request);
  EXPECT_EQ(plain.episode.plans_size(), 1);
  EXPECT_EQ(plain.episode.state(), v1::EPISODE_STATE_NOT_FOUND);
  EXPECT_EQ(plain.episode.stops_size(), plain.episode.plans(0).stops_size());
}

TEST_F(StackTest, F_CancelAndOneEpisodeAtATime) {
  Place("bucket", 4.4, 3.8, 0.0, "c", 248);
  SetFaults(0, 150);  // every robot call slowed: the episode takes seconds
  auto context = Context();
  auto reader = stub_->FindObject(context.get(), Quick("bucket"));
  v1::EpisodeEvent first;
  ASSERT_TRUE(reader->Read(&first));
  // A second search while this one runs.
  const Run second = Find(Quick("bucket"));
  EXPECT_EQ(second.status.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_THAT(second.status.error_message(), HasSubstr(first.episode_id()));
  auto cancel_context = Context();
  v1::CancelEpisodeRequest cancel;
  cancel.set_episode_id(first.episode_id());
  v1::CancelEpisodeResponse cancelled;
  ASSERT_TRUE(stub_->CancelEpisode(cancel_context.get(), cancel, &cancelled).ok());
  EXPECT_EQ(cancelled.state(), v1::EPISODE_STATE_CANCELLED);
  v1::EpisodeEvent event;
  while (reader->Read(&event)) {
  }
  EXPECT_TRUE(reader->Finish().ok());
  EXPECT_EQ(event.state(), v1::EPISODE_STATE_CANCELLED);
  SetFaults(0, 0);
  // Stopped: the robot does not move any more.
  const v1::GetGroundTruthResponse a = Truth();
  absl::SleepFor(absl::Milliseconds(300));
  const v1::GetGroundTruthResponse b = Truth();
  EXPECT_EQ(a.odometer(), b.odometer());
  // Watching a finished episode replays it.
  auto watch_context = Context();
  v1::WatchEpisodeRequest watch;
  watch.set_episode_id(first.episode_id());
  auto watcher = stub_->WatchEpisode(watch_context.get(), watch);
  int replayed = 0;
  while (watcher->Read(&event)) {
    ++replayed;
    EXPECT_EQ(event.sequence(), replayed) << "kept events are numbered from 1 in order";
  }
  EXPECT_TRUE(watcher->Finish().ok());
  EXPECT_GT(replayed, 1);
  EXPECT_EQ(event.state(), v1::EPISODE_STATE_CANCELLED);
  // From a sequence number: only what came after it; past the last, nothing; negative, refused.
  for (const int64_t from : {static_cast<int64_t>(replayed - 1), static_cast<int64_t>(replayed)}) {
    auto from_context = Context();
    v1::WatchEpisodeRequest tail = watch;
    tail.set_from_sequence(from);
    auto tail_reader = stub_->WatchEpisode(from_context.get(), tail);
    std::vector<int64_t> got;
    while (tail_reader->Read(&event)) got.push_back(event.sequence());
    EXPECT_TRUE(tail_reader->Finish().ok());
    EXPECT_EQ(got, from == replayed ? std::vector<int64_t>{} : std::vector<int64_t>{replayed});
  }
  auto negative_context = Context();
  v1::WatchEpisodeRequest negative = watch;
  negative.set_from_sequence(-1);
  auto negative_reader = stub_->WatchEpisode(negative_context.get(), negative);
  while (negative_reader->Read(&event)) {
  }
  const grpc::Status refused = negative_reader->Finish();
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(refused.error_message(), HasSubstr("from_sequence"));
}

TEST_F(StackTest, G_NavigationFaultsStillEndTheEpisode) {
  SetFaults(0.3, 0);
  const absl::Time start = absl::Now();
  const Run run = Find(Quick("bucket"));
  ASSERT_TRUE(run.status.ok()) << run.status.error_message();
  EXPECT_TRUE(run.episode.state() >= v1::EPISODE_STATE_SUCCEEDED)
      << v1::EpisodeState_Name(run.episode.state());
  EXPECT_LT(absl::Now() - start, testing::Bound(absl::Seconds(60)));
  SetFaults(0, 0);
}

// Chaos: 3 in 10 camera images fail. A failed capture costs one view, not the stop: the search
// still finds the target, nothing dies, and the next search (faults off) works.
TEST_F(StackTest, G0_ThirtyPercentImageErrorsStillFindTheTarget) {
  Place("nails", 4.6, 0.7, 0.8, "b", 249);
  v1::SetFaultsRequest faults;
  faults.set_image_error_rate(0.3);
  ASSERT_TRUE(SetFaults(faults).ok());
  const Run run = Find(Quick("nails"));
  SetFaults(0, 0);
  ASSERT_TRUE(run.status.ok()) << run.status.error_message();
  EXPECT_EQ(run.episode.state(), v1::EPISODE_STATE_SUCCEEDED) << run.events.back().message();
  EXPECT_EQ(run.episode.found_waypoint_id(), "b");
  EXPECT_FALSE(orchestrator_->process.WaitExit(absl::Milliseconds(1)).has_value());
  EXPECT_FALSE(sim_->process.WaitExit(absl::Milliseconds(1)).has_value());
  EXPECT_FALSE(perception_->process.WaitExit(absl::Milliseconds(1)).has_value());
  const Run next = Find(Quick("nails"));
  ASSERT_TRUE(next.status.ok()) << next.status.error_message();
  EXPECT_EQ(next.episode.state(), v1::EPISODE_STATE_SUCCEEDED) << next.events.back().message();
  Remove("nails");
}

TEST_F(StackTest, G1_ALeaseLostMidEpisodeIsTakenAgainAndTheSearchFinishes) {
  v1::SetFaultsRequest revoke;
  revoke.set_revoke_lease(true);
  revoke.set_added_latency_ms(20);  // the fault lands while the robot walks
  const Run run = FindWithFaultOnTheWay(Quick("bucket"), revoke);
  ASSERT_TRUE(run.status.ok()) << run.status.error_message();
  EXPECT_EQ(run.episode.state(), v1::EPISODE_STATE_SUCCEEDED) << run.events.back().message();
  EXPECT_TRUE(run.episode.found());
  // The orchestrator took the lease again, and is alive (it used to abort here, exit code 134).
  EXPECT_THAT(orchestrator_->process.Output(), HasSubstr("taking it again"));
  EXPECT_FALSE(orchestrator_->process.WaitExit(absl::Milliseconds(1)).has_value());
  SetFaults(0, 0);
}

TEST_F(StackTest, G2_AnEstopMidEpisodeFailsItAsEstopped) {
  v1::SetFaultsRequest estop;
  estop.set_estop(true);
  estop.set_added_latency_ms(20);
  const Run run = FindWithFaultOnTheWay(Quick("bucket"), estop);
  ASSERT_TRUE(run.status.ok()) << run.status.error_message();
  EXPECT_EQ(run.episode.state(), v1::EPISODE_STATE_FAILED) << run.events.back().message();
  EXPECT_EQ(run.episode.failure_reason(), "estopped");
  EXPECT_THAT(run.events.back().message(), HasSubstr("ESTOP_LEVEL_CUT"));
  for (const v1::StopResult& stop : run.episode.stops()) EXPECT_FALSE(stop.found());
  // Still estopped: a search is refused FAILED_PRECONDITION (someone must release the estop; a
  // client's automatic retry of UNAVAILABLE would not), with ErrorInfo ROBOT_ESTOPPED.
  const Run blocked = Find(Quick("bucket"));
  EXPECT_EQ(blocked.status.error_code(), grpc::StatusCode::FAILED_PRECONDITION)
      << blocked.status.error_message();
  const std::optional<google::rpc::ErrorInfo> info =
      losae::testing::DetailOf<google::rpc::ErrorInfo>(blocked.status);
  ASSERT_TRUE(info.has_value());
  EXPECT_EQ(info->reason(), "ROBOT_ESTOPPED");
  // Released: the next search powers the robot on again and finds the bucket.
  SetFaults(0, 0);
  const Run after = Find(Quick("bucket"));
  ASSERT_TRUE(after.status.ok()) << after.status.error_message();
  EXPECT_EQ(after.episode.state(), v1::EPISODE_STATE_SUCCEEDED) << after.events.back().message();
}

// Chaos: every capture fails. A stop whose camera gave no image was not searched: the episode
// fails "camera unavailable" after three such stops instead of walking the farm and saying "not
// found"; with the camera back the next search finds the target.
TEST_F(StackTest, G3_ChaosABlindRobotFailsCameraUnavailable) {
  v1::SetFaultsRequest blind;
  blind.set_image_error_rate(1.0);
  ASSERT_TRUE(SetFaults(blind).ok());
  const Run run = Find(Quick("bucket"));
  SetFaults(0, 0);
  ASSERT_TRUE(run.status.ok()) << run.status.error_message();
  EXPECT_EQ(run.episode.state(), v1::EPISODE_STATE_FAILED) << run.events.back().message();
  EXPECT_EQ(run.episode.failure_reason(), "camera unavailable");
  EXPECT_THAT(run.events.back().message(), HasSubstr("at 3 stops in a row"));
  EXPECT_TRUE(run.episode.degraded());
  EXPECT_LE(run.episode.stops_size(), 3);
  for (const v1::StopResult& stop : run.episode.stops()) {
    EXPECT_TRUE(stop.skipped());
    EXPECT_EQ(stop.images(), 0);
  }
  const Run next = Find(Quick("bucket"));
  ASSERT_TRUE(next.status.ok()) << next.status.error_message();
  EXPECT_EQ(next.episode.state(), v1::EPISODE_STATE_SUCCEEDED) << next.events.back().message();
}

// Chaos: every navigation fails. No stop reached is no stop searched: FAILED "navigation failed".
TEST_F(StackTest, G4_ChaosARobotThatCannotMoveFailsNavigationFailed) {
  SetFaults(1.0, 0);
  const Run run = Find(Quick("bucket"));
  SetFaults(0, 0);
  ASSERT_TRUE(run.status.ok()) << run.status.error_message();
  EXPECT_EQ(run.episode.state(), v1::EPISODE_STATE_FAILED) << run.events.back().message();
  EXPECT_EQ(run.episode.failure_reason(), "navigation failed");
  EXPECT_FALSE(run.episode.found());
  const Run next = Find(Quick("bucket"));
  ASSERT_TRUE(next.status.ok()) << next.status.error_message();
  EXPECT_EQ(next.episode.state(), v1::EPISODE_STATE_SUCCEEDED) << next.events.back().message();
}

// Chaos: GraphNav loses the robot at a stop, fiducials in view. The episode localizes again at the
// nearest one and goes on; lost again between searches, the next search does the same.
TEST_F(StackTest, G5_ChaosLostLocalizationIsFoundAgainAtTheNearestFiducial) {
  v1::SetFaultsRequest lose;
  lose.set_lose_localization(true);
  const Run run = FindActingOnTheWay(
      Quick("bucket"), [&] { EXPECT_TRUE(SetFaults(lose).ok()); }, v1::EPISODE_STATE_SCANNING);
  ASSERT_TRUE(run.status.ok()) << run.status.error_message();
  EXPECT_EQ(run.episode.state(), v1::EPISODE_STATE_SUCCEEDED) << run.events.back().message();
  EXPECT_THAT(orchestrator_->process.Output(), HasSubstr("localizing again at the nearest fiducial"));
  ASSERT_TRUE(SetFaults(lose).ok());
  const Run next = Find(Quick("bucket"));
  ASSERT_TRUE(next.status.ok()) << next.status.error_message();
  EXPECT_EQ(next.episode.state(), v1::EPISODE_STATE_SUCCEEDED) << next.events.back().message();
}

// Chaos: the robot reboots mid-search (tokens, lease and localization gone, motors off, a new
// odometry frame). The orchestrator logs in again, takes the lease, localizes, stands and goes on.
TEST_F(StackTest, G6_ChaosARebootMidSearchLogsInAgainAndTheSearchFinishes) {
  SetFaults(0, 20);
  const Run run = FindActingOnTheWay(Quick("bucket"), [&] {
    auto context = Context();
    v1::RebootResponse rebooted;
    EXPECT_TRUE(sim_stub_->Reboot(context.get(), {}, &rebooted).ok());
  });
  SetFaults(0, 0);
  ASSERT_TRUE(run.status.ok()) << run.status.error_message();
  EXPECT_EQ(run.episode.state(), v1::EPISODE_STATE_SUCCEEDED) << run.events.back().message();
  EXPECT_TRUE(run.episode.found());
  EXPECT_THAT(orchestrator_->process.Output(), HasSubstr("logging in again"));
  const Run next = Find(Quick("bucket"));
  ASSERT_TRUE(next.status.ok()) << next.status.error_message();
  EXPECT_EQ(next.episode.state(), v1::EPISODE_STATE_SUCCEEDED) << next.events.back().message();
}

// The orchestrator is the robot's estop endpoint: its status says so and how the check-ins go;
// and when it dies, its check-ins stop and the robot cuts its motors within the estop timeout.
TEST_F(StackTest, G7_TheOrchestratorKeepsTheRobotsEstopAliveAndItsDeathCutsTheMotors) {
  Place("nails", 4.6, 0.7, 0.8, "b", 249);
  const Run run = Find(Quick("nails"));
  ASSERT_TRUE(run.status.ok()) << run.status.error_message();
  auto context = Context();
  v1::GetRobotStatusResponse status;
  ASSERT_TRUE(stub_->GetRobotStatus(context.get(), {}, &status).ok());
  EXPECT_TRUE(status.connected());
  EXPECT_TRUE(status.motors_on());
  EXPECT_EQ(status.estop().mode(), "own");
  EXPECT_EQ(status.estop().stop_level(), "NONE");
  EXPECT_TRUE(status.estop().own_endpoint());
  EXPECT_EQ(status.estop().keep_alive_problem(), "");
  const absl::Time checked_in =
      absl::FromUnixNanos(TimeUtil::TimestampToNanoseconds(status.estop().last_check_in()));
  EXPECT_LT(absl::Now() - checked_in, absl::Seconds(5));
  // Killed: no more check-ins; the motors are off within the 5 s timeout (and a margin).
  orchestrator_->process.Signal(SIGKILL);
  ASSERT_TRUE(orchestrator_->process.WaitExit(absl::Seconds(10)).has_value());
  const absl::Time killed = absl::Now();
  bool cut = false;
  while (!cut && absl::Now() - killed < testing::Bound(absl::Seconds(9))) {
    cut = !Truth().motors_on();
    if (!cut) absl::SleepFor(absl::Milliseconds(100));
  }
  EXPECT_TRUE(cut);
  EXPECT_GT(absl::Now() - killed, absl::Seconds(1));  // not at once: at the timeout
  StartOrchestrator();
  const Run next = Find(Quick("nails"));  // registers again and powers on
  ASSERT_TRUE(next.status.ok()) << next.status.error_message();
  EXPECT_EQ(next.episode.state(), v1::EPISODE_STATE_SUCCEEDED) << next.events.back().message();
  Remove("nails");
}

// A detector that can be wrong: every frame misread (one object in view shows another label).
// Candidates the second look does not confirm are recorded and the search goes on; nothing
// misread is declared found.
TEST_F(StackTest, G8_MisreadsAreNotConfirmedAndTheSearchFindsTheRealTarget) {
  Place("nails", 4.6, 0.7, 0.8, "b", 249);
  v1::SetFaultsRequest faults;
  faults.set_false_detection_rate(0.5);
  ASSERT_TRUE(SetFaults(faults).ok());
  const Run run = Find(Quick("nails"));
  faults.set_false_detection_rate(0);
  ASSERT_TRUE(SetFaults(faults).ok());
  ASSERT_TRUE(run.status.ok()) << run.status.error_message();
  const v1::Episode& e = run.episode;
  EXPECT_EQ(e.state(), v1::EPISODE_STATE_SUCCEEDED) << run.events.back().message();
  EXPECT_EQ(e.found_waypoint_id(), "b");
  EXPECT_LT(std::hypot(e.found_position().x() - 4.6, e.found_position().y() - 0.7), 0.5);
  int unconfirmed = 0;
  for (const v1::StopResult& stop : e.stops()) {
    unconfirmed += stop.unconfirmed_size();
    for (const v1::Detection& d : stop.unconfirmed()) {
      EXPECT_EQ(d.label(), "nails");
      // Not the nails themselves: farther from them than one thing reads from two views
      // (search::ConfirmationConfig::same_place_m, 0.25 m); another object misread beside them
      // may be closer than 0.5 m.
      EXPECT_GT(std::hypot(d.position_map().x() - 4.6, d.position_map().y() - 0.7), 0.25);
    }
  }
  EXPECT_EQ(unconfirmed, e.unconfirmed_finds());
  Remove("nails");
}

TEST_F(StackTest, H_BadTargetsAreInvalid) {
  for (const std::string& bad :
       {std::string(""), std::string("   "), std::string("nails\x01"), std::string(300, 'x')}) {
    const Run run = Find(Quick(bad));
    EXPECT_EQ(run.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << "\"" << bad << "\"";
  }
  v1::FindObjectRequest request = Quick("bucket", "astar");
  EXPECT_EQ(Find(request).status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  auto context = Context();
  v1::GetEpisodeRequest get;
  get.set_episode_id("ep-nope");
  v1::Episode episode;
  EXPECT_EQ(stub_->GetEpisode(context.get(), get, &episode).error_code(),
            grpc::StatusCode::NOT_FOUND);
}

TEST_F(StackTest, H1_TargetsResolveToWhatTheDetectorKnows) {
  Place("bucket", 4.4, 3.8, 0.0, "c", 248);  // as D and F do: this test may run alone
  // "pail" is not a label of this farm's detector; WordNet's bucket is {bucket, pail}.
  auto context = Context();
  v1::ResolveTargetRequest resolve;
  resolve.set_text("Pail ");
  v1::ResolveTargetResponse resolved;
  ASSERT_TRUE(stub_->ResolveTarget(context.get(), resolve, &resolved).ok());
  EXPECT_EQ(resolved.resolved_label(), "bucket");
  EXPECT_EQ(resolved.match(), v1::LABEL_MATCH_SYNONYM);
  EXPECT_EQ(resolved.detector(), "aruco");

  // A word the detector has no class for is refused at once, and the robot stays where it is.
  const double odometer = Truth().odometer();
  const absl::Time asked = absl::Now();
  const Run unknown = Find(Quick("unobtainium"));
  EXPECT_LT(absl::Now() - asked, testing::Bound(absl::Seconds(1)));
  EXPECT_EQ(unknown.status.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_THAT(unknown.status.error_message(), HasSubstr("knows no label matching \"unobtainium\""));
  EXPECT_THAT(unknown.status.error_message(), HasSubstr("nearest: "));
  EXPECT_TRUE(unknown.events.empty());
  EXPECT_EQ(Truth().odometer(), odometer);

  const Run pail = Find(Quick("Pail "));
  ASSERT_TRUE(pail.status.ok()) << pail.status.error_message();
  EXPECT_EQ(pail.episode.state(), v1::EPISODE_STATE_SUCCEEDED) << pail.events.back().message();
  EXPECT_EQ(pail.episode.request().target_label(), "bucket");
  EXPECT_EQ(pail.episode.asked_target(), "Pail ");
  EXPECT_THAT(pail.events.front().message(), HasSubstr("target bucket (asked: \"Pail \")"));
}

TEST_F(StackTest, H2_ListsComeInPagesAndFilter) {
  Place("bucket", 4.4, 3.8, 0.0, "c", 248);
  for (int i = 0; i < 2; ++i) ASSERT_TRUE(Find(Quick("bucket")).status.ok());
  // Objects: pages of 2 cover the memory once, in id order, like the unpaged list.
  auto all_context = Context();
  v1::ListObjectsResponse all;
  ASSERT_TRUE(stub_->ListObjects(all_context.get(), {}, &all).ok());
  EXPECT_TRUE(all.next_page_token().empty());
  std::vector<std::string> paged;
  v1::ListObjectsRequest objects;
  objects.set_page_size(2);
  do {
    auto context = Context();
    v1::ListObjectsResponse page;
    ASSERT_TRUE(stub_->ListObjects(context.get(), objects, &page).ok());
    ASSERT_LE(page.objects_size(), 2);
    for (const v1::SeenObject& o : page.objects()) paged.push_back(o.id());
    objects.set_page_token(page.next_page_token());
  } while (!objects.page_token().empty());
  ASSERT_EQ(paged.size(), static_cast<size_t>(all.objects_size()));
  for (int i = 0; i < all.objects_size(); ++i) EXPECT_EQ(paged[i], all.objects(i).id());

  // Episodes: one per page, newest first, each once; filtered by target.
  auto total_context = Context();
  v1::ListEpisodesRequest everything;
  everything.set_page_size(1000);
  v1::ListEpisodesResponse total;
  ASSERT_TRUE(stub_->ListEpisodes(total_context.get(), everything, &total).ok());
  ASSERT_GE(total.episodes_size(), 3);
  const int pages = 2;
  v1::ListEpisodesRequest episodes;
  episodes.set_page_size(1);
  for (int i = 0; i < pages; ++i) {
    auto context = Context();
    v1::ListEpisodesResponse page;
    ASSERT_TRUE(stub_->ListEpisodes(context.get(), episodes, &page).ok());
    ASSERT_EQ(page.episodes_size(), 1);
    EXPECT_EQ(page.episodes(0).id(), total.episodes(i).id());
    // The last episode's page says there is no next one.
    EXPECT_EQ(page.next_page_token().empty(), i + 1 == total.episodes_size());
    episodes.set_page_token(page.next_page_token());
  }
  // The token is bound to its filters.
  episodes.set_target_label("bucket");
  auto mismatch = Context();
  v1::ListEpisodesResponse refused;
  grpc::Status status = stub_->ListEpisodes(mismatch.get(), episodes, &refused);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(status.error_message(), HasSubstr("page_token"));
  episodes.clear_page_token();
  episodes.set_page_size(1000);
  auto buckets_context = Context();
  v1::ListEpisodesResponse buckets;
  ASSERT_TRUE(stub_->ListEpisodes(buckets_context.get(), episodes, &buckets).ok());
  ASSERT_GE(buckets.episodes_size(), 1);
  for (const v1::Episode& e : buckets.episodes()) EXPECT_EQ(e.request().target_label(), "bucket");
  // A timestamp that is none (nanos out of range) is refused, not read as another instant.
  v1::ListEpisodesRequest bad_time;
  bad_time.mutable_started_after()->set_seconds(1700000000);
  bad_time.mutable_started_after()->set_nanos(-5);
  auto bad_context = Context();
  v1::ListEpisodesResponse none;
  status = stub_->ListEpisodes(bad_context.get(), bad_time, &none);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(status.error_message(), HasSubstr("started_after.nanos"));
}

TEST_F(StackTest, I_WithoutReasoningTheSearchGoesOnDegraded) {
  reasoning_->process.Signal(SIGKILL);
  ASSERT_TRUE(reasoning_->process.WaitExit(absl::Seconds(10)).has_value());
  const Run run = Find(Quick("bucket"));
  ASSERT_TRUE(run.status.ok()) << run.status.error_message();
  EXPECT_EQ(run.episode.state(), v1::EPISODE_STATE_SUCCEEDED) << run.events.back().message();
  EXPECT_TRUE(run.episode.degraded());
  EXPECT_THAT(run.episode.degraded_reason(), HasSubstr("reasoning unavailable"));
  // Which service failed, not where it runs: no internal address in what the tablet is shown.
  EXPECT_FALSE(absl::StrContains(run.episode.degraded_reason(), "127.0.0.1"))
      << run.episode.degraded_reason();
  EXPECT_FALSE(absl::StrContains(run.episode.degraded_reason(), reasoning_->address()));
}

double Field(const std::string& json, const std::string& method, const std::string& key) {
  // results.json's "methods": {NAME: {..., KEY: value}}; the harness writes it, the test reads it.
  const size_t at = json.find("\"" + method + "\": {");
  const size_t k = json.find("\"" + key + "\": ", at);
  if (at == std::string::npos || k == std::string::npos) return NAN;
  return std::stod(json.substr(k + key.size() + 4));
}

TEST_F(StackTest, J_SimEvaluationAgreesWithOfflinePathEfficiency) {
  Restart(reasoning_, LOSAE_REASONING, {});  // killed in I
  ASSERT_NE(reasoning_, nullptr);
  const std::string out = *dir_ + "/eval";
  const std::vector<std::string> common = {
      "--world", kWorld,   "--methods", "default,losae,expected_distance", "--starts-per-trial",
      "2",       "--seed", "3"};
  // Offline a stop is searched completely when the robot first reaches it; in sim so it is with
  // the side views taken there at once (the default takes them at once only where they are worth
  // their time, see the episode runner's tests).
  std::vector<std::string> sim = {LOSAE_EVAL,
                                  "--mode",
                                  "sim",
                                  "--out",
                                  out + "/sim",
                                  "--orchestrator-addr",
                                  orchestrator_->address(),
                                  "--sim-addr",
                                  sim_->address()};
  sim.insert(sim.end(), common.begin(), common.end());
  sim.insert(sim.end(), {"--side-views", "every_stop"});
  const testing::CommandResult sim_run = testing::RunCommand(sim, absl::Seconds(300));
  ASSERT_EQ(sim_run.exit_code, 0) << sim_run.output;
  std::vector<std::string> offline = {LOSAE_EVAL, "--mode", "offline", "--out", out + "/offline"};
  offline.insert(offline.end(), common.begin(), common.end());
  const testing::CommandResult offline_run = testing::RunCommand(offline, absl::Seconds(120));
  ASSERT_EQ(offline_run.exit_code, 0) << offline_run.output;
  auto read = [](const std::string& path) {
    std::ifstream in(path);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  };
  const std::string sim_json = read(out + "/sim/results.json"),
                    offline_json = read(out + "/offline/results.json");
  for (const char* method : {"default", "losae", "expected_distance"}) {
    // One search policy: each sim episode's first plan is its offline twin's, stop for stop, and
    // the robot walks no more than 3× what the twin walks.
    EXPECT_DOUBLE_EQ(Field(sim_json, method, "first_plans_agree_with_offline"), 1.0) << method;
    EXPECT_LE(Field(sim_json, method, "worst_sim_offline_distance_ratio"), 3.0) << method;
    const double sr = Field(sim_json, method, "sr"), spl = Field(sim_json, method, "spl");
    const double pe = Field(offline_json, method, "pe_mean");
    // The same trials and starts: the robot finds what the plan finds. SPL counts the last leg to
    // the target and the walk up to it, which PE does not, and the robot may spot the target from
    // a stop before the target's own: agreement within 0.35.
    EXPECT_GE(sr, 0.75) << method << "\n" << sim_run.output;
    EXPECT_NEAR(spl, pe, 0.35) << method << "\n" << sim_run.output;
  }
}

TEST_F(StackTest, K_AfterARebootTheRememberedObjectsStillLeadToTheTarget) {
  auto reset_context = Context();
  v1::ResetRequest reset;
  reset.set_start_waypoint_id("d");
  v1::ResetResponse reset_response;
  ASSERT_TRUE(sim_stub_->Reset(reset_context.get(), reset, &reset_response).ok());
  Place("nails", 4.6, 0.7, 0.8, "b", 249);
  auto list_context = Context();
  v1::ListObjectsResponse before;
  ASSERT_TRUE(stub_->ListObjects(list_context.get(), {}, &before).ok());
  // A reboot where it stands (at its dock): odometry starts over in a new frame, GraphNav has lost
  // the robot, the lease and the tokens are gone. Nothing is explored again.
  auto reboot_context = Context();
  v1::RebootResponse rebooted;
  ASSERT_TRUE(sim_stub_->Reboot(reboot_context.get(), {}, &rebooted).ok());
  const Run run = Find(Quick("nails"));
  ASSERT_TRUE(run.status.ok()) << run.status.error_message();
  EXPECT_EQ(run.episode.state(), v1::EPISODE_STATE_SUCCEEDED) << run.events.back().message();
  EXPECT_EQ(run.episode.found_waypoint_id(), "b");
  EXPECT_NEAR(run.episode.found_position().x(), 4.6, 0.25);
  EXPECT_NEAR(run.episode.found_position().y(), 0.7, 0.25);
  // The memory is in the map frame: what was remembered before the reboot is where it was.
  auto after_context = Context();
  v1::ListObjectsResponse after;
  ASSERT_TRUE(stub_->ListObjects(after_context.get(), {}, &after).ok());
  for (const v1::SeenObject& old : before.objects()) {
    for (const v1::SeenObject& now : after.objects()) {
      if (now.id() != old.id()) continue;
      EXPECT_NEAR(now.position().x(), old.position().x(), 1e-9) << now.label();
    }
  }
}

TEST_F(StackTest, L_ShuttingDownReturnsTheLease) {
  orchestrator_->process.Signal(SIGTERM);
  ASSERT_TRUE(orchestrator_->process.WaitExit(absl::Seconds(30)).has_value());
  // Another client (a tablet's teleop, say) can take the robot at once, without waiting for the
  // lease to go stale.
  auto channel_to = [&](const std::string& authority) {  // the robot routes by :authority
    grpc::ChannelArguments args;
    args.SetString(GRPC_ARG_DEFAULT_AUTHORITY, authority);
    return grpc::CreateCustomChannel(sim_->address(), grpc::InsecureChannelCredentials(), args);
  };
  grpc::ClientContext auth_context;
  bosdyn::api::GetAuthTokenRequest login;
  login.set_username("op");
  login.set_password("e2e-secret");
  bosdyn::api::GetAuthTokenResponse token;
  ASSERT_TRUE(bosdyn::api::AuthService::NewStub(channel_to("auth.spot.robot"))
                  ->GetAuthToken(&auth_context, login, &token)
                  .ok());
  grpc::ClientContext lease_context;
  lease_context.AddMetadata("authorization", "Bearer " + token.token());
  bosdyn::api::AcquireLeaseRequest acquire;
  acquire.set_resource("body");
  acquire.mutable_header()->set_client_name("tablet-teleop");
  bosdyn::api::AcquireLeaseResponse acquired;
  ASSERT_TRUE(bosdyn::api::LeaseService::NewStub(channel_to("api.spot.robot"))
                  ->AcquireLease(&lease_context, acquire, &acquired)
                  .ok());
  EXPECT_EQ(acquired.status(), bosdyn::api::AcquireLeaseResponse::STATUS_OK)
      << acquired.lease_owner().client_name();
  // While it holds the lease the orchestrator cannot take the robot: FAILED_PRECONDITION (a retry
  // alone would not help; UNAVAILABLE would invite one), with an ErrorInfo naming the holder.
  StartOrchestrator();
  const Run refused = Find(Quick("bucket"));
  EXPECT_EQ(refused.status.error_code(), grpc::StatusCode::FAILED_PRECONDITION)
      << refused.status.error_message();
  EXPECT_THAT(refused.status.error_message(), HasSubstr("tablet-teleop"));
  const std::optional<google::rpc::ErrorInfo> info =
      losae::testing::DetailOf<google::rpc::ErrorInfo>(refused.status);
  ASSERT_TRUE(info.has_value());
  EXPECT_EQ(info->reason(), "LEASE_HELD_BY_ANOTHER_CLIENT");
  EXPECT_EQ(info->domain(), "losae.v1");
  EXPECT_EQ(info->metadata().at("holder"), "tablet-teleop");
  // And gives it back, for the tests after this one.
  grpc::ClientContext return_context;
  return_context.AddMetadata("authorization", "Bearer " + token.token());
  bosdyn::api::ReturnLeaseRequest give_back;
  *give_back.mutable_lease() = acquired.lease();
  bosdyn::api::ReturnLeaseResponse returned;
  ASSERT_TRUE(bosdyn::api::LeaseService::NewStub(channel_to("api.spot.robot"))
                  ->ReturnLease(&return_context, give_back, &returned)
                  .ok());
  EXPECT_EQ(returned.status(), bosdyn::api::ReturnLeaseResponse::STATUS_OK);
}

// Chaos: a service killed (kill -9) once the robot is on its way, then started again on its port.
// Each asserts the episode's end and reason, that nothing else died, and that the next search
// works. The orchestrator stopped in L is started again first (its memory is in its database).
TEST_F(StackTest, M_ChaosPlanningKilledMidEpisodeFailsWithTheReason) {
  StartOrchestrator();
  Remove("bucket");  // absent: the search must replan after its first empty stop
  SetFaults(0, 20);
  v1::FindObjectRequest replanning = Quick("bucket");
  replanning.set_replan(true);
  const Run run = FindActingOnTheWay(replanning, [] { planning_->process.Signal(SIGKILL); });
  ASSERT_TRUE(run.status.ok()) << run.status.error_message();
  const v1::Episode& episode = run.episode;
  EXPECT_EQ(episode.state(), v1::EPISODE_STATE_FAILED) << run.events.back().message();
  EXPECT_THAT(episode.failure_reason(), HasSubstr("planning failed"));
  EXPECT_FALSE(orchestrator_->process.WaitExit(absl::Milliseconds(1)).has_value());
  SetFaults(0, 0);
  ASSERT_TRUE(planning_->process.WaitExit(absl::Seconds(10)).has_value());
  Restart(planning_, LOSAE_PLANNING, {});
  ASSERT_NE(planning_, nullptr);
  Place("nails", 4.6, 0.7, 0.8, "b", 249);
  const Run next = Find(Quick("nails"));
  ASSERT_TRUE(next.status.ok()) << next.status.error_message();
  EXPECT_EQ(next.episode.state(), v1::EPISODE_STATE_SUCCEEDED) << next.events.back().message();
}

TEST_F(StackTest, N_ChaosPerceptionKilledMidEpisodeFailsPerceptionUnavailable) {
  SetFaults(0, 20);
  const Run run = FindActingOnTheWay(Quick("bucket"), [] { perception_->process.Signal(SIGKILL); });
  ASSERT_TRUE(run.status.ok()) << run.status.error_message();
  const v1::Episode& episode = run.episode;
  // Not a blind walk over the whole farm to NOT_FOUND: the stops looked at were not searched.
  EXPECT_EQ(episode.state(), v1::EPISODE_STATE_FAILED) << run.events.back().message();
  EXPECT_EQ(episode.failure_reason(), "perception unavailable");
  EXPECT_TRUE(episode.degraded());
  for (const v1::StopResult& stop : episode.stops()) EXPECT_TRUE(stop.skipped());
  EXPECT_FALSE(orchestrator_->process.WaitExit(absl::Milliseconds(1)).has_value());
  SetFaults(0, 0);
  ASSERT_TRUE(perception_->process.WaitExit(absl::Seconds(10)).has_value());
  Restart(perception_, LOSAE_PERCEPTION, {"--label_map=" + kWorld});
  ASSERT_NE(perception_, nullptr);
  // The channel reconnects within seconds of perception's return: the next search finds.
  const Run next = Find(Quick("nails"));
  ASSERT_TRUE(next.status.ok()) << next.status.error_message();
  EXPECT_EQ(next.episode.state(), v1::EPISODE_STATE_SUCCEEDED) << next.events.back().message();
}

// Chaos: the robot's process killed mid-search. Nothing answers: FAILED "robot unreachable" after
// three stops, not NOT_FOUND; with the robot back (a fresh boot) the next search finds the target.
TEST_F(StackTest, N1_ChaosTheRobotKilledMidEpisodeFailsRobotUnreachable) {
  SetFaults(0, 20);
  const Run run = FindActingOnTheWay(Quick("bucket"), [] { sim_->process.Signal(SIGKILL); });
  ASSERT_TRUE(run.status.ok()) << run.status.error_message();
  EXPECT_EQ(run.episode.state(), v1::EPISODE_STATE_FAILED) << run.events.back().message();
  EXPECT_EQ(run.episode.failure_reason(), "robot unreachable") << run.events.back().message();
  EXPECT_FALSE(orchestrator_->process.WaitExit(absl::Milliseconds(1)).has_value());
  ASSERT_TRUE(sim_->process.WaitExit(absl::Seconds(10)).has_value());
  Restart(sim_, LOSAE_SPOT_SIM,
          {"--world=" + kWorld, "--start=d", "--username=op",
           "--password_file=" + *dir_ + "/robot-password", "--sim_control"});
  ASSERT_NE(sim_, nullptr);
  delete sim_stub_;
  sim_stub_ = v1::SimControl::NewStub(
                  grpc::CreateChannel(sim_->address(), grpc::InsecureChannelCredentials()))
                  .release();
  Place("nails", 4.6, 0.7, 0.8, "b", 249);
  const Run next = Find(Quick("nails"));
  ASSERT_TRUE(next.status.ok()) << next.status.error_message();
  EXPECT_EQ(next.episode.state(), v1::EPISODE_STATE_SUCCEEDED) << next.events.back().message();
}

// Chaos: the lease revoked twice in one search. The first time it is taken again; the second
// time the episode fails "lease lost" (one retake per episode), and the next search succeeds.
TEST_F(StackTest, N2_ChaosALeaseRevokedTwiceFailsLeaseLostAndTheNextSearchSucceeds) {
  Remove("bucket");  // absent: the search goes on long enough for two revocations
  SetFaults(0, 20);
  v1::SetFaultsRequest revoke;
  revoke.set_revoke_lease(true);
  revoke.set_added_latency_ms(20);
  auto context = Context();
  auto reader = stub_->FindObject(context.get(), Quick("bucket"));
  v1::EpisodeEvent event;
  int revoked = 0, walks = 0;
  std::string last_message, episode_id;
  while (reader->Read(&event)) {
    episode_id = event.episode_id();
    last_message = event.message();
    // Once on the way to the first stop, once on the way to the third.
    if (event.state() == v1::EPISODE_STATE_NAVIGATING && event.stop_index() > walks) {
      walks = event.stop_index();
      if (walks == 1 || walks == 3) {
        ASSERT_TRUE(SetFaults(revoke).ok());
        ++revoked;
      }
    }
  }
  ASSERT_TRUE(reader->Finish().ok());
  SetFaults(0, 0);
  ASSERT_EQ(revoked, 2) << last_message;
  const v1::Episode episode = GetEpisode(episode_id);
  EXPECT_EQ(episode.state(), v1::EPISODE_STATE_FAILED) << last_message;
  EXPECT_EQ(episode.failure_reason(), "lease lost") << last_message;
  const Run next = Find(Quick("nails"));
  ASSERT_TRUE(next.status.ok()) << next.status.error_message();
  EXPECT_EQ(next.episode.state(), v1::EPISODE_STATE_SUCCEEDED) << next.events.back().message();
}

TEST_F(StackTest, O_ChaosOrchestratorKilledMidEpisodeLeavesItInterruptedAndTheMemoryIntact) {
  auto list_context = Context();
  v1::ListObjectsResponse before;
  ASSERT_TRUE(stub_->ListObjects(list_context.get(), {}, &before).ok());
  SetFaults(0, 20);
  std::string episode_id;
  {
    auto context = Context();
    auto reader = stub_->FindObject(context.get(), Quick("bucket"));
    v1::EpisodeEvent event;
    while (reader->Read(&event)) {
      episode_id = event.episode_id();
      if (event.state() == v1::EPISODE_STATE_NAVIGATING) {
        orchestrator_->process.Signal(SIGKILL);
        break;
      }
    }
    context->TryCancel();
  }
  ASSERT_TRUE(orchestrator_->process.WaitExit(absl::Seconds(10)).has_value());
  SetFaults(0, 0);
  StartOrchestrator();
  const v1::Episode interrupted = GetEpisode(episode_id);
  EXPECT_EQ(interrupted.state(), v1::EPISODE_STATE_FAILED);
  EXPECT_EQ(interrupted.failure_reason(), "interrupted");
  auto after_context = Context();
  v1::ListObjectsResponse after;
  ASSERT_TRUE(stub_->ListObjects(after_context.get(), {}, &after).ok());
  EXPECT_EQ(after.objects_size(), before.objects_size());
  const Run next = Find(Quick("nails"));
  ASSERT_TRUE(next.status.ok()) << next.status.error_message();
  EXPECT_EQ(next.episode.state(), v1::EPISODE_STATE_SUCCEEDED) << next.events.back().message();
}

// A farm tablet's session, through gRPC only: explore, the stream dropped and re-attached; type
// part of a label and take a suggestion; search, drop the connection on the way, read the refusal
// of a second search from its ErrorInfo and re-attach from the sequence number it had, drawing the
// live map from the events; draw the farm from GetFarm; look at the picture of the find and the
// episode's map; cancel a second search mid-walk; and page through the episodes.
TEST_F(StackTest, P_ATabletSessionThroughGrpcOnly) {
  // The exploration, with the tablet's Wi-Fi dropping after its first waypoint: the robot goes
  // on, and the tablet re-attaches from the last event it had.
  v1::ExploreEvent explored_to;
  {
    auto context = Context();
    auto reader = stub_->Explore(context.get(), v1::ExploreRequest());  // every waypoint
    ASSERT_TRUE(reader->Read(&explored_to));
    context->TryCancel();
    (void)reader->Finish();
  }
  ASSERT_FALSE(explored_to.exploration_id().empty());
  {
    auto context = Context();
    v1::WatchExplorationRequest resume;
    resume.set_exploration_id(explored_to.exploration_id());
    resume.set_from_sequence(explored_to.sequence());
    auto reader = stub_->WatchExploration(context.get(), resume);
    v1::ExploreEvent event, last = explored_to;
    while (reader->Read(&event)) {
      EXPECT_EQ(event.sequence(), last.sequence() + 1);
      last = event;
    }
    const grpc::Status explored = reader->Finish();
    ASSERT_TRUE(explored.ok()) << explored.error_message();
    EXPECT_EQ(last.state(), v1::EXPLORATION_STATE_DONE);
    EXPECT_EQ(last.waypoint_index(), last.waypoint_count()) << "every waypoint swept";
  }
  // "nai" → the detector's "nails" among the suggestions.
  auto context = Context();
  v1::ResolveTargetRequest typed;
  typed.set_text("nai");
  v1::ResolveTargetResponse suggested;
  ASSERT_TRUE(stub_->ResolveTarget(context.get(), typed, &suggested).ok());
  ASSERT_THAT(suggested.suggestions(), ::testing::Contains("nails"));

  Place("nails", 4.6, 0.7, 0.8, "b", 249);
  ASSERT_TRUE(
      SetTimeScale(0.1).ok());  // the robot walks at ten times real time: walks take a while
  v1::FindObjectRequest find;
  find.set_target_label("nails");
  find.set_grasp(false);
  std::vector<v1::EpisodeEvent> events;
  {
    auto find_context = Context();
    auto reader = stub_->FindObject(find_context.get(), find);
    v1::EpisodeEvent event;
    while (reader->Read(&event)) {
      events.push_back(event);
      if (event.live()) break;  // the tablet's Wi-Fi drops on the first walk
    }
    find_context->TryCancel();
    (void)reader->Finish();
  }
  ASSERT_FALSE(events.empty());
  ASSERT_TRUE(events.back().live()) << "no live event before the connection dropped";
  const std::string id = events.front().episode_id();
  // The tablet, back on line, asks again: refused with the running episode in an ErrorInfo, from
  // which it offers "watch it" (no words parsed).
  {
    const Run again = Find(find);
    EXPECT_EQ(again.status.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
    const std::optional<google::rpc::ErrorInfo> why =
        losae::testing::DetailOf<google::rpc::ErrorInfo>(again.status);
    ASSERT_TRUE(why.has_value()) << again.status.error_message();
    EXPECT_EQ(why->reason(), "EPISODE_RUNNING");
    EXPECT_EQ(why->metadata().at("episode_id"), id);
  }
  // Re-attached from where the dropped stream was: the episode went on without the tablet, and
  // no event the tablet had is sent again.
  const int64_t had = events.back().sequence();
  ASSERT_GE(had, 1);
  std::vector<v1::EpisodeEvent> watched;
  {
    auto resume_context = Context();
    v1::WatchEpisodeRequest resume;
    resume.set_episode_id(id);
    resume.set_from_sequence(had);
    auto resumed = stub_->WatchEpisode(resume_context.get(), resume);
    v1::EpisodeEvent event;
    int64_t last = had;
    while (resumed->Read(&event)) {
      watched.push_back(event);
      if (event.live()) {
        EXPECT_EQ(event.sequence(), last) << "a live event follows the last kept one";
        continue;
      }
      EXPECT_EQ(event.sequence(), last + 1) << event.message();
      last = event.sequence();
    }
    ASSERT_TRUE(resumed->Finish().ok());
  }
  {
    // From the start (from_sequence 0): the whole kept history, numbered from 1.
    auto replay_context = Context();
    v1::WatchEpisodeRequest replay;
    replay.set_episode_id(id);
    auto replayer = stub_->WatchEpisode(replay_context.get(), replay);
    v1::EpisodeEvent event;
    int64_t n = 0;
    while (replayer->Read(&event)) EXPECT_EQ(event.sequence(), ++n);
    ASSERT_TRUE(replayer->Finish().ok());
    EXPECT_GT(n, had);
  }
  ASSERT_TRUE(SetTimeScale(0).ok());
  ASSERT_FALSE(watched.empty());
  EXPECT_EQ(watched.back().state(), v1::EPISODE_STATE_SUCCEEDED) << watched.back().message();
  // The live map: poses move along each walk toward its stop, whose coordinates the route gives.
  std::map<std::string, std::pair<double, double>> at;
  for (const v1::EpisodeEvent& e : events)
    for (const v1::Waypoint& w : e.route_ahead()) at[w.id()] = {w.x(), w.y()};
  int live = 0, moving = 0;
  const v1::EpisodeEvent* before = nullptr;
  for (const v1::EpisodeEvent& e : watched) {
    for (const v1::Waypoint& w : e.route_ahead()) at[w.id()] = {w.x(), w.y()};
    if (!e.live()) continue;
    ++live;
    if (before != nullptr && before->current_waypoint_id() == e.current_waypoint_id()) {
      const auto [x, y] = at[e.current_waypoint_id()];
      const double was = std::hypot(before->robot_pose().x() - x, before->robot_pose().y() - y);
      const double now = std::hypot(e.robot_pose().x() - x, e.robot_pose().y() - y);
      moving += now < was;
    }
    before = &e;
  }
  EXPECT_GE(live, 2);
  EXPECT_GE(moving, 1);
  // The tablet draws its own map from GetFarm: the waypoints (map frame), the edges, the rooms and
  // the remembered objects; the route events' waypoints are the farm's, at the same place and in
  // the same room ("going to the shed"), and the rooms are the world file's.
  context = Context();
  v1::GetFarmResponse farm;
  ASSERT_TRUE(stub_->GetFarm(context.get(), v1::GetFarmRequest(), &farm).ok());
  std::map<std::string, const v1::Waypoint*> farm_waypoint;
  for (const v1::Waypoint& w : farm.map().waypoints()) farm_waypoint[w.id()] = &w;
  const absl::StatusOr<world::World> tiny = world::LoadWorldFile(kWorld);
  ASSERT_TRUE(tiny.ok()) << tiny.status();
  ASSERT_EQ(farm_waypoint.size(), tiny->waypoints.size());
  for (const world::Waypoint& w : tiny->waypoints) {
    ASSERT_TRUE(farm_waypoint.count(w.id)) << w.id;
    EXPECT_EQ(farm_waypoint[w.id]->room(), w.room) << w.id;
  }
  int named = 0;
  for (const std::vector<v1::EpisodeEvent>* stream : {&events, &watched}) {
    for (const v1::EpisodeEvent& e : *stream) {
      for (const v1::Waypoint& w : e.route_ahead()) {
        ASSERT_TRUE(farm_waypoint.count(w.id())) << w.id();
        EXPECT_EQ(w.room(), farm_waypoint[w.id()]->room()) << w.id();
        EXPECT_NEAR(w.x(), farm_waypoint[w.id()]->x(), 1e-6) << w.id();
        EXPECT_NEAR(w.y(), farm_waypoint[w.id()]->y(), 1e-6) << w.id();
        named += !w.room().empty();
      }
    }
  }
  EXPECT_GT(named, 0);
  {  // Drawn as an app would: edges, waypoints, the objects, and the robot's poses on top.
    double min_x = 1e9, min_y = 1e9, max_x = -1e9, max_y = -1e9;
    for (const v1::Waypoint& w : farm.map().waypoints()) {
      min_x = std::min(min_x, w.x()), max_x = std::max(max_x, w.x());
      min_y = std::min(min_y, w.y()), max_y = std::max(max_y, w.y());
    }
    const double scale = 380 / std::max(1.0, std::max(max_x - min_x, max_y - min_y));
    const auto pixel = [&](double x, double y) {
      return cv::Point(10 + static_cast<int>((x - min_x) * scale),
                       390 - static_cast<int>((y - min_y) * scale));
    };
    cv::Mat app(400, 400, CV_8UC3, cv::Scalar(255, 255, 255));
    for (const v1::Edge& edge : farm.map().edges()) {
      ASSERT_TRUE(farm_waypoint.count(edge.from()) && farm_waypoint.count(edge.to()));
      const v1::Waypoint& a = *farm_waypoint[edge.from()];
      const v1::Waypoint& b = *farm_waypoint[edge.to()];
      cv::line(app, pixel(a.x(), a.y()), pixel(b.x(), b.y()), cv::Scalar(200, 200, 200), 2);
    }
    for (const v1::SeenObject& o : farm.objects())
      cv::circle(app, pixel(o.position().x(), o.position().y()), 3, cv::Scalar(0, 0, 255), -1);
    int on_the_farm = 0;
    for (const v1::EpisodeEvent& e : watched) {
      if (!e.live()) continue;
      const cv::Point p = pixel(e.robot_pose().x(), e.robot_pose().y());
      on_the_farm += p.x >= 0 && p.x < 400 && p.y >= 0 && p.y < 400;
    }
    EXPECT_EQ(on_the_farm, live) << "the robot's poses are in the farm's frame";
    EXPECT_GT(farm.objects_size(), 0);
    EXPECT_GT(cv::countNonZero(app.reshape(1) != 255), 100);
  }

  // The picture of the find, decoded as the tablet would.
  const v1::Episode episode = GetEpisode(id);
  ASSERT_TRUE(episode.found());
  const std::string& jpeg = episode.found_image();
  const cv::Mat found = Decode(jpeg);
  ASSERT_FALSE(found.empty()) << "the found image does not decode";
  EXPECT_GT(found.cols, 8);
  EXPECT_GT(found.rows, 8);
  // The episode's map as a PNG.
  context = Context();
  v1::GetEpisodeMapRequest map_request;
  map_request.set_episode_id(id);
  map_request.set_width(480);
  v1::GetEpisodeMapResponse map;
  ASSERT_TRUE(stub_->GetEpisodeMap(context.get(), map_request, &map).ok());
  const cv::Mat drawn = Decode(map.png());
  ASSERT_FALSE(drawn.empty()) << "the episode map does not decode";
  EXPECT_EQ(drawn.cols, 480);
  EXPECT_EQ(drawn.rows, 349);

  // A second search, cancelled while the robot walks.
  ASSERT_TRUE(SetTimeScale(0.1).ok());
  auto second_context = Context();
  auto second = stub_->FindObject(second_context.get(), Quick("nails"));
  v1::EpisodeEvent event;
  while (second->Read(&event) && !event.live()) {
  }
  ASSERT_TRUE(event.live()) << event.message();
  auto cancel_context = Context();
  v1::CancelEpisodeRequest cancel;
  cancel.set_episode_id(event.episode_id());
  v1::CancelEpisodeResponse cancelled;
  ASSERT_TRUE(stub_->CancelEpisode(cancel_context.get(), cancel, &cancelled).ok());
  while (second->Read(&event)) {
  }
  EXPECT_TRUE(second->Finish().ok());
  ASSERT_TRUE(SetTimeScale(0).ok());
  EXPECT_EQ(event.state(), v1::EPISODE_STATE_CANCELLED);
  // Page through the episodes, newest first: the cancelled search, then the one that found.
  context = Context();
  v1::ListEpisodesRequest page_request;
  page_request.set_page_size(1);
  v1::ListEpisodesResponse page;
  ASSERT_TRUE(stub_->ListEpisodes(context.get(), page_request, &page).ok());
  ASSERT_EQ(page.episodes_size(), 1);
  EXPECT_EQ(page.episodes(0).id(), event.episode_id());
  ASSERT_FALSE(page.next_page_token().empty());
  page_request.set_page_token(page.next_page_token());
  context = Context();
  v1::ListEpisodesResponse next;
  ASSERT_TRUE(stub_->ListEpisodes(context.get(), page_request, &next).ok());
  ASSERT_EQ(next.episodes_size(), 1);
  EXPECT_EQ(next.episodes(0).id(), id);

  Remove("nails");
}

// With --update_memory an exploration's sweeps are looks like a search's: the shovel carried from
// e to a is missed at e and, seen at a while missing, re-anchored there (one entry, not two);
// each refresh sweeps only the waypoints asked for.
TEST_F(StackTest, Q_AnExplorationThatLearnsFromItsLooksFollowsAMovedObject) {
  StartOrchestrator({"--update_memory=true"});
  ASSERT_TRUE(Explore().ok());
  ASSERT_EQ(Remembered("shovel").objects_size(), 1);
  EXPECT_EQ(Remembered("shovel").objects(0).waypoint_id(), "e");
  Remove("shovel");
  Place("shovel", 0.5, 0.5, 0.0, "a", 2);

  v1::ExploreRequest at_e;
  at_e.add_waypoint_ids("e");
  at_e.mutable_stale_after()->set_seconds(0);
  std::vector<v1::ExploreEvent> events;
  ASSERT_TRUE(Explore(&events, at_e).ok());
  ASSERT_EQ(events.size(), 2u);  // e, then done
  EXPECT_EQ(events[0].waypoint_id(), "e");
  EXPECT_EQ(events[0].memory().missed(), 1) << events[0].message();
  EXPECT_EQ(events[0].memory().refreshed(), 1);  // the hammer by it
  EXPECT_EQ(Remembered("shovel").objects(0).state(), v1::OBJECT_STATE_UNCONFIRMED);

  v1::ExploreRequest at_a;
  at_a.add_waypoint_ids("a");
  events.clear();
  ASSERT_TRUE(Explore(&events, at_a).ok());
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0].memory().moved(), 1) << events[0].message();
  EXPECT_EQ(events[0].new_objects_size(), 0);
  const v1::ListObjectsResponse moved = Remembered("shovel");
  ASSERT_EQ(moved.objects_size(), 1);
  EXPECT_EQ(moved.objects(0).waypoint_id(), "a");
  EXPECT_EQ(moved.objects(0).state(), v1::OBJECT_STATE_PRESENT);
  EXPECT_NEAR(moved.objects(0).position().x(), 0.5, 0.1);

  Remove("shovel");
  Place("shovel", 8.5, 2.5, 0.0, "e", 2);
  StartOrchestrator();
}

// A search's looks keep the memory as an exploration's do: the shovel carried from e to a is shown
// at a after one search that looked at both places (one entry), and the water tap taken away is
// gone after the looks that should have seen it (a search that covers every place looks at c
// once; two of them miss it twice).
TEST_F(StackTest, R_ASearchsLooksFollowAMovedObjectAndDropARemovedOne) {
  StartOrchestrator({"--update_memory=true"});
  {  // The farm as it is (Q left the shovel's memory at a), explored afresh.
    auto context = Context();
    v1::ForgetObjectsRequest all;
    all.set_all(true);
    v1::ForgetObjectsResponse forgot;
    ASSERT_TRUE(stub_->ForgetObjects(context.get(), all, &forgot).ok());
  }
  ASSERT_TRUE(Explore().ok());
  ASSERT_EQ(Remembered("shovel").objects_size(), 1);
  ASSERT_EQ(Remembered("water tap").objects_size(), 1);
  Remove("shovel");
  Place("shovel", 0.5, 0.5, 0.0, "a", 2);
  Remove("water tap");

  // The nails are nowhere: the search covers every place before NOT_FOUND.
  const Run first = Find(Quick("nails"));
  ASSERT_TRUE(first.status.ok()) << first.status.error_message();
  ASSERT_EQ(first.episode.state(), v1::EPISODE_STATE_NOT_FOUND) << first.events.back().message();
  const v1::ListObjectsResponse shovel = Remembered("shovel");
  ASSERT_EQ(shovel.objects_size(), 1);
  // Where it now lies (its waypoint: the one it was seen from closest in this search).
  EXPECT_NEAR(shovel.objects(0).position().x(), 0.5, 0.15);
  EXPECT_NEAR(shovel.objects(0).position().y(), 0.5, 0.15);
  EXPECT_EQ(shovel.objects(0).state(), v1::OBJECT_STATE_PRESENT);
  EXPECT_NE(Remembered("water tap").objects(0).state(), v1::OBJECT_STATE_PRESENT);
  int moved = 0, missed = 0;
  for (const v1::StopResult& stop : first.episode.stops()) {
    moved += stop.memory().moved();
    missed += stop.memory().missed();
  }
  EXPECT_EQ(moved, 1);
  EXPECT_GE(missed, 2);  // the shovel at e, the tap at c

  const Run second = Find(Quick("nails"));
  ASSERT_EQ(second.episode.state(), v1::EPISODE_STATE_NOT_FOUND) << second.events.back().message();
  const v1::ListObjectsResponse tap = Remembered("water tap");
  ASSERT_EQ(tap.objects_size(), 1);
  EXPECT_EQ(tap.objects(0).state(), v1::OBJECT_STATE_GONE);
  EXPECT_GE(tap.objects(0).misses(), 2);

  Remove("shovel");
  Place("shovel", 8.5, 2.5, 0.0, "e", 2);
  Place("water tap", 4.5, 3.5, 0.5, "c", 1);
  StartOrchestrator();
}

// A thing a metre from a waypoint, under the hand camera's sweep, is looked at when the sweep did
// not settle it: taken away, the next sweep misses it and the one after finds it gone (with
// --sweep_check_radius_m=0 the sweep's frames hold it in too few: it stays present however often
// the waypoint is swept).
TEST_F(StackTest, S_ASweepMissesAThingTakenAwayFromBesideItsWaypoint) {
  StartOrchestrator({"--update_memory=true"});
  Remove("shovel");
  Place("shovel", 1.0, 0.3, 0.0, "a", 2);
  v1::ExploreRequest at_a;
  at_a.add_waypoint_ids("a");
  at_a.mutable_stale_after()->set_seconds(0);
  ASSERT_TRUE(Explore(nullptr, at_a).ok());
  v1::ListObjectsResponse shovel = Remembered("shovel");
  ASSERT_EQ(shovel.objects_size(), 1);
  ASSERT_NEAR(shovel.objects(0).position().x(), 1.0, 0.15);
  ASSERT_EQ(shovel.objects(0).state(), v1::OBJECT_STATE_PRESENT);
  Remove("shovel");
  std::vector<v1::ExploreEvent> events;
  ASSERT_TRUE(Explore(&events, at_a).ok());
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0].memory().missed(), 1) << events[0].message();
  EXPECT_EQ(Remembered("shovel").objects(0).state(), v1::OBJECT_STATE_UNCONFIRMED);
  ASSERT_TRUE(Explore(nullptr, at_a).ok());
  EXPECT_EQ(Remembered("shovel").objects(0).state(), v1::OBJECT_STATE_GONE);

  Place("shovel", 8.5, 2.5, 0.0, "e", 2);
  StartOrchestrator();
}

// A thing on a shelf at the robot's side, 1.5 m up and 0.64 m from the waypoint, is above every
// view of the sweep's three pitches, and one on the ground 0.79 m off is too near for them at
// some bearings (before the raised views, at 5 of 24 bearings 0.6-0.8 m off with the robot
// facing -y, this one among them); the raised views hold both.
TEST_F(StackTest, T_ASweepHoldsAShelfAndTheGroundAtTheRobotsSide) {
  Remove("shovel");
  Place("shovel", -0.45, 0.45, 1.5, "a", 2);
  Remove("water tap");
  Place("water tap", 0.0, -0.79, 0.0, "a", 1);
  v1::ExploreRequest at_a;
  at_a.add_waypoint_ids("a");
  at_a.mutable_stale_after()->set_seconds(0);
  const auto remembered_at = [](const std::string& label, double x, double y) {
    int near = 0;
    const v1::ListObjectsResponse seen = Remembered(label);
    for (const v1::SeenObject& o : seen.objects()) {
      near += std::hypot(o.position().x() - x, o.position().y() - y) < 0.15;
    }
    return near;
  };
  StartOrchestrator({"--raised_views=false"});
  ASSERT_TRUE(Explore(nullptr, at_a).ok());
  EXPECT_EQ(remembered_at("shovel", -0.45, 0.45), 0);
  StartOrchestrator();
  ASSERT_TRUE(Explore(nullptr, at_a).ok());
  EXPECT_EQ(remembered_at("shovel", -0.45, 0.45), 1);
  EXPECT_EQ(remembered_at("water tap", 0.0, -0.79), 1);
  // A lower shelf, 1.2 m up and 0.67 m off: below the shelf ring's view, in the table ring's.
  Remove("shovel");
  Place("shovel", 0.5, 0.45, 1.2, "a", 2);
  ASSERT_TRUE(Explore(nullptr, at_a).ok());
  EXPECT_EQ(remembered_at("shovel", 0.5, 0.45), 1);

  Remove("shovel");
  Place("shovel", 8.5, 2.5, 0.0, "e", 2);
  Remove("water tap");
  Place("water tap", 4.5, 3.5, 0.5, "c", 1);
}

// With tokens configured, no service is open: planning, reasoning (which spends the LLM key),
// perception and the simulator's SimControl (remote estop, faults) refuse a call without a token
// as the orchestrator does, and serve one with a token. SimControl is not served unless asked for.
TEST(AccessTest, WithTokensEveryServiceRefusesACallWithoutOne) {
  const std::string dir = ::testing::TempDir() + "/access-test";
  std::system(("mkdir -p " + dir).c_str());
  const std::string token = "orchestrator-test-token-0123456789abcdef";
  std::ofstream(dir + "/tokens") << "orchestrator:" << token << "\n";
  std::ofstream(dir + "/robot-password") << "access-secret\n";
  const std::string tokens = "--auth_tokens_file=" + dir + "/tokens";
  auto start = [](const std::string& binary, const std::vector<std::string>& args) {
    absl::StatusOr<testing::RunningService> service =
        testing::StartService(binary, args, absl::Seconds(60));
    EXPECT_TRUE(service.ok()) << binary << ": " << service.status();
    return service;
  };
  auto planning = start(LOSAE_PLANNING, {tokens});
  auto reasoning = start(LOSAE_REASONING, {tokens});
  auto perception = start(LOSAE_PERCEPTION, {tokens, "--label_map=" + kWorld});
  auto sim = start(LOSAE_SPOT_SIM, {tokens, "--sim_control", "--world=" + kWorld, "--username=op",
                                    "--password_file=" + dir + "/robot-password"});
  auto closed_sim = start(LOSAE_SPOT_SIM, {"--world=" + kWorld, "--username=op",
                                           "--password_file=" + dir + "/robot-password"});
  ASSERT_TRUE(planning.ok() && reasoning.ok() && perception.ok() && sim.ok() && closed_sim.ok());
  auto channel = [](const testing::RunningService& service) {
    return grpc::CreateChannel(service.address(), grpc::InsecureChannelCredentials());
  };
  // Each call with and without the token: the code of each.
  auto codes = [&](const std::function<grpc::Status(grpc::ClientContext*)>& call) {
    std::pair<grpc::StatusCode, grpc::StatusCode> result;
    for (bool with_token : {false, true}) {
      grpc::ClientContext context;
      context.set_deadline(absl::ToChronoTime(absl::Now() + absl::Seconds(20)));
      if (with_token) context.AddMetadata("authorization", "Bearer " + token);
      (with_token ? result.second : result.first) = call(&context).error_code();
    }
    return result;
  };
  auto plan = v1::PlanningService::NewStub(channel(*planning));
  auto score = v1::ReasoningService::NewStub(channel(*reasoning));
  auto detect = v1::PerceptionService::NewStub(channel(*perception));
  auto control = v1::SimControl::NewStub(channel(*sim));
  const std::map<std::string, std::pair<grpc::StatusCode, grpc::StatusCode>> seen = {
      {"planning", codes([&](grpc::ClientContext* c) {
         v1::PlanSearchResponse r;
         return plan->PlanSearch(c, {}, &r);
       })},
      {"reasoning", codes([&](grpc::ClientContext* c) {
         v1::ScoreObjectsRequest q;
         q.set_target_label("drill");
         q.add_seen_labels("hammer");
         v1::ScoreObjectsResponse r;
         return score->ScoreObjects(c, q, &r);
       })},
      {"perception", codes([&](grpc::ClientContext* c) {
         v1::ListLabelsResponse r;
         return detect->ListLabels(c, {}, &r);
       })},
      {"sim control", codes([&](grpc::ClientContext* c) {
         v1::GetGroundTruthResponse r;
         return control->GetGroundTruth(c, {}, &r);
       })},
  };
  for (const auto& [name, code] : seen) {
    EXPECT_EQ(code.first, grpc::StatusCode::UNAUTHENTICATED) << name << " without a token";
    EXPECT_NE(code.second, grpc::StatusCode::UNAUTHENTICATED) << name << " with the token";
  }
  EXPECT_EQ(seen.at("reasoning").second, grpc::StatusCode::OK);
  EXPECT_EQ(seen.at("sim control").second, grpc::StatusCode::OK);
  // Not asked for: not served at all.
  grpc::ClientContext context;
  v1::GetGroundTruthResponse truth;
  EXPECT_EQ(v1::SimControl::NewStub(channel(*closed_sim))
                ->GetGroundTruth(&context, {}, &truth)
                .error_code(),
            grpc::StatusCode::UNIMPLEMENTED);
}

}  // namespace
}  // namespace losae
