// The real losae-planning over gRPC: a plan, every bad input of the API, and random garbage.
#include <cmath>
#include <random>
#include <string>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "gmock/gmock.h"
#include "grpcpp/client_context.h"
#include "grpcpp/create_channel.h"
#include "grpcpp/security/credentials.h"
#include "gtest/gtest.h"
#include "losae/v1/planning.grpc.pb.h"
#include "tests/testing/subprocess.h"
#include "tests/testing/timing.h"

namespace losae {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

class PlanningServiceTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    absl::StatusOr<testing::RunningService> started = testing::StartService(LOSAE_PLANNING);
    ASSERT_TRUE(started.ok()) << started.status();
    server_ = new testing::RunningService(*std::move(started));
    stub_ = v1::PlanningService::NewStub(
                grpc::CreateChannel(server_->address(), grpc::InsecureChannelCredentials()))
                .release();
  }
  static void TearDownTestSuite() {
    delete stub_;
    delete server_;
  }

  static grpc::Status Plan(const v1::PlanSearchRequest& request, v1::PlanSearchResponse* response,
                           absl::Duration deadline = absl::Seconds(20)) {
    grpc::ClientContext context;
    context.set_deadline(absl::ToChronoTime(absl::Now() + deadline));
    return stub_->PlanSearch(&context, request, response);
  }

  // The planner's hand example: S-A 2, A-B 2, S-C 3, C-D 4.
  static v1::PlanSearchRequest HandRequest() {
    v1::PlanSearchRequest request;
    for (auto [id, x, y, room] :
         std::vector<std::tuple<const char*, double, double, const char*>>{{"S", 0, 0, ""},
                                                                           {"A", 2, 0, "shed"},
                                                                           {"B", 4, 0, "shed"},
                                                                           {"C", 0, 3, "yard"},
                                                                           {"D", 0, 7, "yard"}}) {
      v1::Waypoint* w = request.mutable_graph()->add_waypoints();
      w->set_id(id);
      w->set_x(x);
      w->set_y(y);
      w->set_room(room);
    }
    for (auto [a, b, length] : std::vector<std::tuple<const char*, const char*, double>>{
             {"S", "A", 2}, {"A", "B", 2}, {"S", "C", 3}, {"C", "D", 4}}) {
      v1::Edge* e = request.mutable_graph()->add_edges();
      e->set_from(a);
      e->set_to(b);
      e->set_length(length);
    }
    request.set_start_waypoint_id("S");
    for (auto [label, waypoint, p] :
         std::vector<std::tuple<const char*, const char*, double>>{{"rake", "A", 0.1},
                                                                   {"hammer", "B", 0.25},
                                                                   {"nail box", "B", 0.15},
                                                                   {"water tap", "C", 0.2},
                                                                   {"shovel", "D", 0.3}}) {
      v1::ScoredObject* o = request.add_objects();
      o->set_label(label);
      o->set_waypoint_id(waypoint);
      o->set_probability(p);
    }
    return request;
  }

  static void ExpectInvalid(const v1::PlanSearchRequest& request, const std::string& message) {
    v1::PlanSearchResponse response;
    grpc::Status status = Plan(request, &response);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << message;
    EXPECT_THAT(status.error_message(), HasSubstr(message));
  }

  static testing::RunningService* server_;
  static v1::PlanningService::Stub* stub_;
};

testing::RunningService* PlanningServiceTest::server_ = nullptr;
v1::PlanningService::Stub* PlanningServiceTest::stub_ = nullptr;

std::vector<std::string> Order(const v1::PlanSearchResponse& response) {
  std::vector<std::string> ids;
  for (const v1::PlannedStop& stop : response.stops()) ids.push_back(stop.waypoint_id());
  return ids;
}

TEST_F(PlanningServiceTest, HealthIsServingForThePlanningService) {
  EXPECT_EQ(testing::RunCommand({LOSAE_HEALTH_PROBE, "--addr", server_->address(), "--service",
                                 "losae.v1.PlanningService"})
                .exit_code,
            0);
}

TEST_F(PlanningServiceTest, PlansTheHandExampleWithEveryObjective) {
  v1::PlanSearchRequest request = HandRequest();
  v1::PlanSearchResponse response;
  // No objective: the default, expected_time (4 s + 6 s per object of scan, 1 m/s, miss rate 0.1).
  request.clear_objective();
  ASSERT_TRUE(Plan(request, &response).ok());
  EXPECT_EQ(response.objective(), "expected_time");
  EXPECT_THAT(Order(response), ElementsAre("B", "C", "D", "A"));
  EXPECT_NEAR(response.expected_seconds(), 40.93, 1e-9);
  request.mutable_params()->set_scan_seconds_per_stop(0);
  request.mutable_params()->set_scan_seconds_per_object(0);
  request.mutable_params()->set_miss_rate(0);
  response.Clear();
  ASSERT_TRUE(Plan(request, &response).ok());
  EXPECT_THAT(Order(response), ElementsAre("A", "B", "C", "D"));  // the expected walk alone
  request.mutable_params()->set_walk_speed_mps(-1);
  EXPECT_EQ(Plan(request, &response).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  request.mutable_params()->Clear();

  request.set_objective("losae");
  response.Clear();
  ASSERT_TRUE(Plan(request, &response).ok());
  EXPECT_THAT(Order(response), ElementsAre("B", "A", "C", "D"));
  EXPECT_NEAR(response.cost(), 15.0 - (0.4 + 0.05 + 0.2 / 3 + 0.075), 1e-12);
  EXPECT_EQ(response.objective(), "losae");
  EXPECT_EQ(response.solver_used(), "exact");
  EXPECT_TRUE(response.optimal());
  EXPECT_EQ(response.give_up_index(), 3);
  EXPECT_THAT(response.stops(0).route(), ElementsAre("S", "A", "B"));
  EXPECT_THAT(response.stops(0).labels(), ElementsAre("hammer", "nail box"));
  EXPECT_GE(response.solve_seconds(), 0.0);

  request.set_objective("expected_distance");
  response.Clear();
  ASSERT_TRUE(Plan(request, &response).ok());
  EXPECT_THAT(Order(response), ElementsAre("A", "B", "C", "D"));
  EXPECT_NEAR(response.expected_distance(), 8.5, 1e-12);

  request.set_objective("room_search");
  for (auto [name, p] : std::vector<std::pair<const char*, double>>{{"shed", 0.3}, {"yard", 0.7}}) {
    v1::RoomProbability* room = request.add_rooms();
    room->set_name(name);
    room->set_probability(p);
  }
  for (auto [id, s] : std::vector<std::pair<const char*, double>>{
           {"A", 0.9}, {"B", 0.5}, {"C", 0.2}, {"D", 0.8}}) {
    v1::WaypointSimilarity* sim = request.add_similarity();
    sim->set_waypoint_id(id);
    sim->set_similarity(s);
  }
  response.Clear();
  ASSERT_TRUE(Plan(request, &response).ok());
  EXPECT_THAT(Order(response), ElementsAre("D", "C", "A", "B"));

  // The paper's baselines search around the most likely object or waypoint; the orderings follow
  // the probabilities alone.
  const std::vector<std::pair<std::string, std::vector<std::string>>> rules = {
      {"hottest_object", {"D", "C", "A", "B"}},
      {"hottest_waypoint", {"B", "A", "C", "D"}},
      {"object_order", {"D", "B", "C", "A"}},
      {"waypoint_order", {"B", "D", "C", "A"}}};
  for (const auto& [objective, order] : rules) {
    request.set_objective(objective);
    response.Clear();
    ASSERT_TRUE(Plan(request, &response).ok()) << objective;
    EXPECT_EQ(Order(response), order) << objective;
  }
}

TEST_F(PlanningServiceTest, ParamsAndUnreachableStopsComeBack) {
  v1::PlanSearchRequest request = HandRequest();
  request.mutable_params()->set_stop_mass(0.5);
  v1::Waypoint* island = request.mutable_graph()->add_waypoints();
  island->set_id("island");
  island->set_x(50);
  v1::ScoredObject* far = request.add_objects();
  far->set_label("buoy");
  far->set_waypoint_id("island");
  far->set_probability(0.5);
  v1::PlanSearchResponse response;
  ASSERT_TRUE(Plan(request, &response).ok());
  EXPECT_EQ(response.give_up_index(), 1);
  EXPECT_THAT(response.unreachable_waypoint_ids(), ElementsAre("island"));
  EXPECT_EQ(response.stops_size(), 4);
}

TEST_F(PlanningServiceTest, ACallWithoutADeadlineIsPlanned) {
  // As grpcurl sends it unless given -max-time: the budget used to narrow to a negative int.
  grpc::ClientContext context;
  v1::PlanSearchResponse response;
  const grpc::Status status = stub_->PlanSearch(&context, HandRequest(), &response);
  ASSERT_TRUE(status.ok()) << status.error_message();
  EXPECT_GT(response.stops_size(), 0);
}

TEST_F(PlanningServiceTest, BadInputGetsInvalidArgumentNamingTheProblem) {
  v1::PlanSearchRequest request = HandRequest();
  request.set_start_waypoint_id("nowhere");
  ExpectInvalid(request, "start_waypoint_id \"nowhere\": unknown waypoint");

  request = HandRequest();
  request.mutable_objects(0)->set_waypoint_id("W9");
  ExpectInvalid(request, "objects[0] (\"rake\"): unknown waypoint \"W9\"");

  // A negative budget is refused, not replaced by the default.
  request = HandRequest();
  request.mutable_params()->set_time_budget_ms(-5);
  ExpectInvalid(request, "time_budget_ms must be within 0..60000, got -5");

  for (double bad : {-0.5, std::nan(""), static_cast<double>(INFINITY)}) {
    request = HandRequest();
    request.mutable_objects(1)->set_probability(bad);
    ExpectInvalid(request, "objects[1] (\"hammer\"): probability must be finite and non-negative");
  }

  request = HandRequest();
  for (v1::ScoredObject& o : *request.mutable_objects()) o.set_probability(0);
  ExpectInvalid(request, "all object probabilities are zero");

  request = HandRequest();
  request.mutable_graph()->mutable_waypoints(3)->set_id("A");
  ExpectInvalid(request, "duplicate waypoint id \"A\"");

  request = HandRequest();
  request.mutable_graph()->mutable_edges(2)->set_length(-1);
  ExpectInvalid(request, "edges[2] (S - C): negative length");

  request = HandRequest();
  request.set_objective("teleport");
  ExpectInvalid(request, "unknown objective \"teleport\"");

  request = HandRequest();
  request.set_solver("oracle");
  ExpectInvalid(request, "unknown solver \"oracle\"");

  request = HandRequest();
  for (int i = 0; i < 100001; ++i) {
    v1::Waypoint* w = request.mutable_graph()->add_waypoints();
    w->set_id(absl::StrCat("x", i));
  }
  ExpectInvalid(request, "the limit is 100000");
}

TEST_F(PlanningServiceTest, RandomGarbageNeverCrashesTheServer) {
  std::mt19937_64 rng(1234);
  std::uniform_int_distribution<int> small(0, 12);
  std::uniform_real_distribution<double> value(-5, 50);
  const std::vector<std::string> names = {"losae",          "expected_distance", "room_search",
                                          "hottest_object", "hottest_waypoint",  "?"};
  const std::vector<std::string> solvers = {"auto", "exact", "heuristic", "permutation", ""};
  for (int round = 0; round < 300; ++round) {
    v1::PlanSearchRequest request;
    const int waypoints = small(rng);
    for (int i = 0; i < waypoints; ++i) {
      v1::Waypoint* w = request.mutable_graph()->add_waypoints();
      w->set_id(absl::StrCat("w", small(rng)));
      w->set_x(round % 17 == 0 ? std::nan("") : value(rng));
      w->set_y(value(rng));
      if (small(rng) < 4) w->set_room(absl::StrCat("r", small(rng) % 3));
    }
    for (int e = small(rng); e > 0; --e) {
      v1::Edge* edge = request.mutable_graph()->add_edges();
      edge->set_from(absl::StrCat("w", small(rng)));
      edge->set_to(absl::StrCat("w", small(rng)));
      if (small(rng) < 5) edge->set_length(value(rng));
    }
    for (int o = small(rng); o > 0; --o) {
      v1::ScoredObject* object = request.add_objects();
      object->set_label("x");
      object->set_waypoint_id(absl::StrCat("w", small(rng)));
      object->set_probability(value(rng));
    }
    for (int r = small(rng) % 4; r > 0; --r) {
      v1::RoomProbability* room = request.add_rooms();
      room->set_name(absl::StrCat("r", small(rng) % 4));
      room->set_probability(value(rng));
    }
    request.set_start_waypoint_id(absl::StrCat("w", small(rng)));
    request.set_objective(names[static_cast<size_t>(small(rng)) % names.size()]);
    request.set_solver(solvers[static_cast<size_t>(small(rng)) % solvers.size()]);
    request.mutable_params()->set_stop_mass(small(rng) == 0 ? 2.0 : 0.95);
    v1::PlanSearchResponse response;
    grpc::Status status = Plan(request, &response, absl::Seconds(10));
    EXPECT_TRUE(status.ok() || status.error_code() == grpc::StatusCode::INVALID_ARGUMENT)
        << status.error_code() << " " << status.error_message();
  }
  // Still alive and answering.
  v1::PlanSearchResponse response;
  EXPECT_TRUE(Plan(HandRequest(), &response).ok());
}

TEST_F(PlanningServiceTest, TheHeuristicRespectsTheCallersDeadline) {
  v1::PlanSearchRequest request;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> coord(0, 100);
  for (int i = 0; i < 300; ++i) {
    v1::Waypoint* w = request.mutable_graph()->add_waypoints();
    w->set_id(absl::StrCat("w", 1000 + i));
    w->set_x(coord(rng));
    w->set_y(coord(rng));
    if (i > 0) {
      v1::Edge* e = request.mutable_graph()->add_edges();
      e->set_from(absl::StrCat("w", 1000 + i - 1));
      e->set_to(absl::StrCat("w", 1000 + i));
    }
    v1::ScoredObject* o = request.add_objects();
    o->set_label("thing");
    o->set_waypoint_id(absl::StrCat("w", 1000 + i));
    o->set_probability(1.0 + i % 7);
  }
  request.set_start_waypoint_id("w1150");
  request.set_solver("heuristic");
  request.mutable_params()->set_time_budget_ms(60000);
  v1::PlanSearchResponse response;
  const absl::Time begun = absl::Now();
  // Asked for a 60 s budget, the heuristic would search for seconds; the service caps the budget by
  // the caller's 2 s deadline, so the answer arrives in time.
  grpc::Status status = Plan(request, &response, absl::Seconds(2));
  EXPECT_TRUE(status.ok()) << status.error_message();
  EXPECT_LT(absl::Now() - begun, testing::Bound(absl::Seconds(2)));
  EXPECT_EQ(response.stops_size(), 300);
}

}  // namespace
}  // namespace losae
