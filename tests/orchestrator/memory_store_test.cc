// The orchestrator's stored state: the object memory (merging, instances, filters, forgetting,
// where targets were found), the episode store (upsert, lists without events, restarts) and the
// learned store, on either engine: SQLite files, or (LOSAE_TEST_STORE=postgresql, its own ctest
// entry) databases on a real PostgreSQL server this binary starts.
#include <cstdio>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "absl/strings/match.h"
#include "absl/time/clock.h"
#include "common/store/database.h"
#include "google/protobuf/util/time_util.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "services/orchestrator/core/episode_store.h"
#include "services/orchestrator/core/explorer.h"
#include "services/orchestrator/core/learned_store.h"
#include "services/orchestrator/core/object_memory.h"
#include "services/orchestrator/core/read_cache.h"
#include "tests/testing/postgres_server.h"

namespace losae::orchestrator {
namespace {

bool OnPostgresql() {
  const char* engine = std::getenv("LOSAE_TEST_STORE");
  return engine != nullptr && std::string(engine) == "postgresql";
}

// The server of the PostgreSQL run, started before the first test and stopped after the last.
class PostgresEnvironment : public ::testing::Environment {
 public:
  void SetUp() override {
    if (!OnPostgresql()) return;
    absl::StatusOr<std::unique_ptr<testing::PostgresServer>> started =
        testing::PostgresServer::Start();
    ASSERT_TRUE(started.ok()) << started.status();
    server = *std::move(started);
  }
  void TearDown() override { server.reset(); }
  static inline std::unique_ptr<testing::PostgresServer> server;
};
::testing::Environment* const kPostgres =
    ::testing::AddGlobalTestEnvironment(new PostgresEnvironment);

// A new, empty store: a SQLite file, or a database of its own on the test server.
std::string TempDb(const char* name) {
  if (OnPostgresql()) {
    static int count = 0;
    if (PostgresEnvironment::server == nullptr) return "postgresql://no-test-server";
    absl::StatusOr<std::string> uri =
        PostgresEnvironment::server->CreateDatabase(absl::StrCat("t", ++count, "_", name));
    EXPECT_TRUE(uri.ok()) << uri.status();
    return uri.ok() ? *uri : "postgresql://no-test-database";
  }
  const std::string path =
      ::testing::TempDir() + "/" + name + "-" + std::to_string(getpid()) + ".db";
  std::remove(path.c_str());
  return path;
}

// A SQLite file written by an older build, made with `schema`.
void WriteOldSqliteFile(const std::string& path, const char* schema) {
  absl::StatusOr<std::unique_ptr<store::Database>> old = store::OpenSqlite(path);
  ASSERT_TRUE(old.ok()) << old.status();
  ASSERT_TRUE((*old)->Exec(schema).ok());
}

Sighting At(const std::string& label, const std::string& waypoint, double x, double y,
            double camera_distance, double confidence = 0.9) {
  Sighting s;
  s.label = label;
  s.waypoint_id = waypoint;
  s.position = {x, y, 0.5};
  s.confidence = confidence;
  s.camera_pose = {{x - camera_distance, y, 0.7}, {1, 0, 0, 0}};
  s.time = absl::Now();
  return s;
}

TEST(ObjectMemoryTest, SightingsOfOneObjectMergeAndInstancesStayApart) {
  const std::string path = TempDb("memory");
  {
    auto memory = *ObjectMemory::Open(path);
    auto first = memory->Record(At("hammer", "w2", 1.0, 2.0, 3.0), 0.4);
    ASSERT_TRUE(first.ok());
    EXPECT_TRUE(first->second);
    // The same hammer seen again, closer, from another waypoint, 10 cm off: one entry, the mean
    // position, the closer view's waypoint, the best confidence.
    auto again = memory->Record(At("hammer", "w3", 1.1, 2.0, 1.0, 0.95), 0.4);
    ASSERT_TRUE(again.ok());
    EXPECT_FALSE(again->second);
    EXPECT_EQ(again->first.id, first->first.id);
    EXPECT_NEAR(again->first.position.x, 1.05, 1e-9);
    EXPECT_EQ(again->first.waypoint_id, "w3");
    EXPECT_EQ(again->first.sightings, 2);
    EXPECT_DOUBLE_EQ(again->first.confidence, 0.95);
    // A farther view does not take the waypoint back.
    auto far = memory->Record(At("hammer", "w9", 1.05, 2.0, 5.0), 0.4);
    EXPECT_EQ(far->first.waypoint_id, "w3");
    // Another hammer 3 m away, and a bucket where the hammer is: separate entries.
    EXPECT_TRUE(memory->Record(At("hammer", "w5", 4.0, 2.0, 1.0), 0.4)->second);
    EXPECT_TRUE(memory->Record(At("bucket", "w3", 1.05, 2.0, 1.0), 0.4)->second);
    EXPECT_EQ(memory->List()->size(), 3u);
    EXPECT_EQ(memory->List("hammer")->size(), 2u);
    EXPECT_EQ(memory->List("", "w3")->size(), 2u);
    EXPECT_EQ(memory->List("hammer", "w5")->size(), 1u);
    ASSERT_TRUE(
        memory->RecordFound({"nails", "w3", {1.2, 2.1, 0.8}, absl::Now() - absl::Hours(1)}).ok());
    ASSERT_TRUE(memory->RecordFound({"nails", "w5", {4.1, 2.1, 0.8}, absl::Now()}).ok());
  }
  // Reopened: everything is still there.
  auto memory = *ObjectMemory::Open(path);
  ASSERT_EQ(memory->List()->size(), 3u);
  auto last = memory->LastFound("nails");
  ASSERT_TRUE(last.ok() && last->has_value());
  EXPECT_EQ((*last)->waypoint_id, "w5");
  EXPECT_FALSE(memory->LastFound("drill")->has_value());
  const int64_t bucket = memory->List("bucket")->front().id;
  EXPECT_EQ(*memory->Forget({bucket, 999}), 1);
  EXPECT_EQ(memory->List()->size(), 2u);
  EXPECT_EQ(*memory->Clear(), 2);
  EXPECT_TRUE(memory->List()->empty());
  EXPECT_FALSE(memory->LastFound("nails")->has_value());
}

v1::Episode MakeEpisode(const std::string& id, v1::EpisodeState state, int seconds_ago) {
  v1::Episode e;
  e.set_id(id);
  e.mutable_request()->set_target_label("nails");
  e.mutable_request()->set_method("losae");
  e.set_state(state);
  *e.mutable_started() = google::protobuf::util::TimeUtil::SecondsToTimestamp(
      absl::ToUnixSeconds(absl::Now()) - seconds_ago);
  v1::EpisodeEvent* event = e.add_events();
  event->set_episode_id(id);
  event->set_state(state);
  return e;
}

// A frame from `camera` looking along +x, nothing in front of anything: what is 0.3-3 m ahead and
// in the picture should show.
FrameGeometry LookingAlongX(const geometry::Vec3& camera) {
  FrameGeometry frame;
  frame.map_T_camera = geometry::Se3::FromMatrix(camera, {0, 0, 1, -1, 0, 0, 0, -1, 0});
  frame.fx = frame.fy = 500;
  frame.cx = 320;
  frame.cy = 240;
  frame.width = 640;
  frame.height = 480;
  frame.depth_m = [](int, int) -> std::optional<double> { return 50.0; };
  return frame;
}

// The memory's objects (of `label`, at `waypoint`, when given); none when it cannot be read.
std::vector<MemoryObject> Objects(ObjectMemory& memory, const std::string& label = "",
                                  const std::string& waypoint = "") {
  absl::StatusOr<std::vector<MemoryObject>> objects = memory.List(label, waypoint);
  EXPECT_TRUE(objects.ok()) << objects.status();
  return objects.ok() ? *std::move(objects) : std::vector<MemoryObject>{};
}

std::vector<RememberedPlace> Places(ObjectMemory& memory) {
  std::vector<RememberedPlace> places;
  for (const MemoryObject& o : Objects(memory)) places.push_back({o.id, o.label, o.position, std::nullopt});
  return places;
}

// One stop's two frames from `camera`, the first showing `seen` (label, x, y).
StopObservations OneFrame(ObjectMemory& memory, const geometry::Vec3& camera,
                          const std::vector<std::tuple<std::string, double, double>>& seen) {
  StopObservations stop;
  const FrameGeometry frame = LookingAlongX(camera);
  std::vector<ObjectSighting> sightings;
  for (const auto& [label, x, y] : seen)
    sightings.push_back({label, {x, y, 0.5}, 0.9, frame.map_T_camera});
  stop.AddFrame(frame, sightings, Places(memory));
  stop.AddFrame(frame, {}, Places(memory));
  return stop;
}

TEST(ObjectMemoryTest, ALookThatMissesAnObjectDoubtsItAndAMovedOneIsReanchoredNotDuplicated) {
  auto memory = *ObjectMemory::Open(TempDb("living"));
  const MemoryPolicy policy;
  const int64_t bucket = memory->Record(At("bucket", "w1", 2.0, 0.0, 1.0), 0.4)->first.id;
  const int64_t hose = memory->Record(At("hose", "w1", 2.0, 0.4, 1.0), 0.4)->first.id;
  ASSERT_TRUE(memory->Record(At("crate", "w7", 21.0, 5.5, 1.0), 0.4).ok());
  const absl::Time t0 = absl::Now();

  // At w1 nothing shows where the bucket and the hose were: one miss each, doubted.
  absl::StatusOr<MemoryChanges> at_w1 = memory->ApplyStop(OneFrame(*memory, {0, 0, 1}, {}), "w1", t0, policy);
  ASSERT_TRUE(at_w1.ok()) << at_w1.status();
  EXPECT_EQ(at_w1->missed, 2);
  EXPECT_THAT(at_w1->missed_ids, ::testing::UnorderedElementsAre(bucket, hose));
  EXPECT_EQ(at_w1->gone, 0);
  for (const MemoryObject& o : Objects(*memory, "", "w1")) EXPECT_EQ(StateOf(o, policy), ObjectState::kUnconfirmed);

  // At w7 a bucket by the crate: the missing bucket was moved there — the same entry, re-anchored.
  absl::StatusOr<MemoryChanges> at_w7 = memory->ApplyStop(
      OneFrame(*memory, {19.5, 5.0, 1.0}, {{"bucket", 21.0, 5.0}, {"crate", 21.0, 5.5}}), "w7",
      t0 + absl::Minutes(1), policy);
  ASSERT_TRUE(at_w7.ok()) << at_w7.status();
  EXPECT_EQ(at_w7->moved, 1);
  EXPECT_EQ(at_w7->refreshed, 1);  // the crate
  EXPECT_EQ(at_w7->added, 0);
  ASSERT_EQ(Objects(*memory, "bucket").size(), 1u);
  const MemoryObject moved = Objects(*memory, "bucket").front();
  EXPECT_EQ(moved.id, bucket);
  EXPECT_EQ(moved.waypoint_id, "w7");
  EXPECT_NEAR(moved.position.x, 21.0, 1e-9);
  EXPECT_EQ(StateOf(moved, policy), ObjectState::kPresent);
  absl::StatusOr<std::vector<HistoryEntry>> history = memory->History(bucket);
  ASSERT_TRUE(history.ok());
  ASSERT_EQ(history->size(), 1u);
  EXPECT_EQ(history->front().waypoint_id, "w7");

  // At w1 again the hose is missed a second time: gone. The bucket is no longer expected there.
  absl::StatusOr<MemoryChanges> again = memory->ApplyStop(OneFrame(*memory, {0, 0, 1}, {}), "w1",
                                                          t0 + absl::Minutes(2), policy);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->missed, 1);
  EXPECT_THAT(again->missed_ids, ::testing::ElementsAre(hose));
  EXPECT_EQ(again->gone, 1);
  for (const MemoryObject& o : Objects(*memory)) {
    if (o.id == hose) {
      EXPECT_EQ(StateOf(o, policy), ObjectState::kGone);
    }
    if (o.id == bucket) {
      EXPECT_EQ(o.misses, 0);
    }
  }
  // Seen where remembered, it is present again.
  ASSERT_TRUE(memory->ApplyStop(OneFrame(*memory, {0, 0, 1}, {{"hose", 2.1, 0.4}}), "w1",
                                t0 + absl::Minutes(3), policy)
                  .ok());
  for (const MemoryObject& o : Objects(*memory, "hose")) EXPECT_EQ(StateOf(o, policy), ObjectState::kPresent);
}

TEST(ObjectMemoryTest, SeenElsewhereBeforeItsOldPlaceIsFoundEmptyItBecomesOneEntryAtTheMiss) {
  auto memory = *ObjectMemory::Open(TempDb("moved-later"));
  const MemoryPolicy policy;
  const int64_t bucket = memory->Record(At("bucket", "w1", 2.0, 0.0, 1.0), 0.4)->first.id;
  const absl::Time t0 = absl::Now() + absl::Seconds(1);
  ASSERT_TRUE(memory->BeginSession(t0 - absl::Milliseconds(500)).ok());  // a later search
  // Seen by the crate first, while nothing says the old one is missing: perhaps a second bucket.
  absl::StatusOr<MemoryChanges> first =
      memory->ApplyStop(OneFrame(*memory, {19.5, 5.0, 1.0}, {{"bucket", 21.0, 5.0}}), "w7", t0, policy);
  ASSERT_TRUE(first.ok());
  EXPECT_EQ(first->added, 1);
  ASSERT_EQ(Objects(*memory, "bucket").size(), 2u);
  EXPECT_EQ(first->added_ids, std::vector<int64_t>{Objects(*memory, "bucket").back().id});
  // Its old place then found empty: the bucket by the crate is the same one, moved.
  absl::StatusOr<MemoryChanges> second =
      memory->ApplyStop(OneFrame(*memory, {0, 0, 1}, {}), "w1", t0 + absl::Minutes(1), policy);
  ASSERT_TRUE(second.ok());
  EXPECT_EQ(second->missed, 1);
  EXPECT_EQ(second->gone, 0);
  EXPECT_EQ(second->moved, 1);
  EXPECT_TRUE(second->added_ids.empty());
  ASSERT_EQ(Objects(*memory, "bucket").size(), 1u);
  const MemoryObject one = Objects(*memory, "bucket").front();
  EXPECT_EQ(one.id, bucket);
  EXPECT_EQ(one.waypoint_id, "w7");
  EXPECT_EQ(one.misses, 0);
  EXPECT_EQ(one.sightings, 2);
}

// Two buckets seen in one exploration are two: one missed once is doubted, not merged into the
// other; only once it is gone is the other taken for it.
TEST(ObjectMemoryTest, TwoOfAKindFirstSeenInOneSessionStayTwoAtAMiss) {
  auto memory = *ObjectMemory::Open(TempDb("two-buckets"));
  const MemoryPolicy policy;
  const absl::Time t0 = absl::Now();
  ASSERT_TRUE(memory->BeginSession(t0 - absl::Seconds(1)).ok());
  ASSERT_TRUE(memory->ApplyStop(OneFrame(*memory, {0, 0, 1}, {{"bucket", 2.0, 0.0}}), "w1", t0, policy).ok());
  ASSERT_TRUE(memory->ApplyStop(OneFrame(*memory, {19.5, 5.0, 1.0}, {{"bucket", 21.0, 5.0}}), "w7",
                                t0 + absl::Seconds(30), policy)
                  .ok());
  ASSERT_EQ(Objects(*memory, "bucket").size(), 2u);
  ASSERT_TRUE(memory->BeginSession(t0 + absl::Hours(1)).ok());
  // w1 looked at, nothing there, `hours` after the exploration.
  auto empty_w1 = [&](int hours) {
    return memory->ApplyStop(OneFrame(*memory, {0, 0, 1}, {}), "w1", t0 + absl::Hours(hours), policy);
  };
  absl::StatusOr<MemoryChanges> missed = empty_w1(1);
  ASSERT_TRUE(missed.ok());
  EXPECT_EQ(missed->missed, 1);
  EXPECT_EQ(missed->moved, 0);
  EXPECT_EQ(Objects(*memory, "bucket").size(), 2u);
  absl::StatusOr<MemoryChanges> gone = empty_w1(2);
  ASSERT_TRUE(gone.ok());
  EXPECT_EQ(gone->gone, 1);
  EXPECT_EQ(gone->moved, 1);
  EXPECT_EQ(Objects(*memory, "bucket").size(), 1u);
}

TEST(ObjectMemoryTest, AHistoryKeepsItsNewestPlacesOnly) {
  auto memory = *ObjectMemory::Open(TempDb("history"));
  MemoryPolicy policy;
  policy.history_per_object = 3;
  policy.gone_after_misses = 1;
  const int64_t bucket = memory->Record(At("bucket", "w1", 2.0, 0.0, 1.0), 0.4)->first.id;
  absl::Time t = absl::Now() + absl::Seconds(1);
  // Carried between two places five times: each time missed at one, seen at the other.
  for (int i = 0; i < 5; ++i) {
    const double y = i % 2 == 0 ? 1.0 : 0.0;
    StopObservations stop = OneFrame(*memory, {0, 0, 1}, {{"bucket", 2.0, y}});
    ASSERT_TRUE(memory->ApplyStop(stop, "w1", t, policy).ok());
    t += absl::Minutes(1);
  }
  EXPECT_EQ(Objects(*memory, "bucket").size(), 1u);
  absl::StatusOr<std::vector<HistoryEntry>> history = memory->History(bucket);
  ASSERT_TRUE(history.ok());
  EXPECT_EQ(history->size(), 3u);
  EXPECT_GT(history->front().time, history->back().time);  // newest first
  ASSERT_EQ(*memory->Forget({bucket}), 1);
  EXPECT_TRUE(memory->History(bucket)->empty());
}

TEST(ObjectMemoryTest, AMemoryWrittenBeforeMissesOpensWithEveryObjectPresent) {
  if (OnPostgresql()) GTEST_SKIP() << "SQLite files from before the schema had versions";
  const std::string path = TempDb("old-schema");
  {
    WriteOldSqliteFile(path, R"sql(
CREATE TABLE objects (
  id INTEGER PRIMARY KEY AUTOINCREMENT,
  label TEXT NOT NULL, waypoint TEXT NOT NULL,
  x REAL, y REAL, z REAL, confidence REAL,
  cam_x REAL, cam_y REAL, cam_z REAL, cam_qw REAL, cam_qx REAL, cam_qy REAL, cam_qz REAL,
  first_seen REAL, last_seen REAL, sightings INTEGER);
INSERT INTO objects (label, waypoint, x, y, z, confidence, cam_x, cam_y, cam_z, cam_qw, cam_qx,
  cam_qy, cam_qz, first_seen, last_seen, sightings)
  VALUES ('bucket', 'w1', 2, 0, 0.5, 0.9, 0, 0, 1, 1, 0, 0, 0, 1, 1, 3);
)sql");
  }
  absl::StatusOr<std::unique_ptr<ObjectMemory>> memory = ObjectMemory::Open(path);
  ASSERT_TRUE(memory.ok()) << memory.status();
  absl::StatusOr<std::vector<MemoryObject>> objects = (*memory)->List();
  ASSERT_TRUE(objects.ok()) << objects.status();
  ASSERT_EQ(objects->size(), 1u);
  EXPECT_EQ(objects->front().misses, 0);
  EXPECT_EQ(objects->front().sightings, 3);
  EXPECT_TRUE((*memory)->ApplyStop(OneFrame(**memory, {0, 0, 1}, {}), "w1", absl::Now(), {}).ok());
  EXPECT_EQ(Objects(**memory).front().misses, 1);
}

TEST(LearnedStoreTest, SamplesKeepTheirSearchesInVainAndAnOlderStoreOpensWithNone) {
  if (OnPostgresql()) GTEST_SKIP() << "SQLite files from before the schema had versions";
  const std::string path = TempDb("learned-old");
  {
    WriteOldSqliteFile(path, R"sql(
CREATE TABLE calibration_samples (
  episode_id TEXT PRIMARY KEY, added REAL NOT NULL, belief TEXT NOT NULL, true_waypoint TEXT NOT NULL);
INSERT INTO calibration_samples VALUES ('ep-1', 1, '0.5	w1
0.5	w2
', 'w2');
)sql");
  }
  absl::StatusOr<std::unique_ptr<LearnedStore>> store = LearnedStore::Open(path);
  ASSERT_TRUE(store.ok()) << store.status();
  ASSERT_TRUE((*store)->AddCalibrationSample("ep-2", {{{"", "w1", 1.0}}, "w1", 2}).ok());
  absl::StatusOr<std::vector<search::CalibrationSample>> samples = (*store)->CalibrationSamples(10);
  ASSERT_TRUE(samples.ok()) << samples.status();
  ASSERT_EQ(samples->size(), 2u);
  EXPECT_EQ((*samples)[0].true_waypoint, "w2");
  EXPECT_EQ((*samples)[0].belief.size(), 2u);
  EXPECT_EQ((*samples)[0].vain_searches, 0);
  EXPECT_EQ((*samples)[1].vain_searches, 2);
  // Reopened (the column there now), the same.
  store = LearnedStore::Open(path);
  ASSERT_TRUE(store.ok()) << store.status();
  EXPECT_EQ((*store)->CalibrationSamples(10)->back().vain_searches, 2);
}

TEST(ObjectMemoryTest, EachWaypointKeepsItsLatestSweepAcrossARestartUntilCleared) {
  const std::string path = TempDb("sweeps");
  const absl::Time t0 = absl::FromUnixSeconds(1800000000);
  {
    auto memory = *ObjectMemory::Open(path);
    EXPECT_TRUE(memory->LastSwept()->empty());
    ASSERT_TRUE(memory->MarkSwept("w1", t0).ok());
    ASSERT_TRUE(memory->MarkSwept("w2", t0 + absl::Hours(1)).ok());
    ASSERT_TRUE(memory->MarkSwept("w1", t0 + absl::Hours(2)).ok());
    // A sweep stamped earlier than the one kept (a clock stepped back) does not make it older.
    ASSERT_TRUE(memory->MarkSwept("w2", t0).ok());
  }
  auto memory = *ObjectMemory::Open(path);
  absl::StatusOr<std::map<std::string, absl::Time>> swept = memory->LastSwept();
  ASSERT_TRUE(swept.ok()) << swept.status();
  ASSERT_EQ(swept->size(), 2u);
  EXPECT_EQ(swept->at("w1"), t0 + absl::Hours(2));
  EXPECT_EQ(swept->at("w2"), t0 + absl::Hours(1));
  ASSERT_TRUE(memory->Clear().ok());
  EXPECT_TRUE(memory->LastSwept()->empty());
}

TEST(ExploreScopeTest, OnlyWaypointsNotSweptWithinTheAgeAreStaleNeverSweptOnesAlways) {
  const absl::Time now = absl::FromUnixSeconds(1800000000);
  const std::map<std::string, absl::Time> swept = {{"a", now - absl::Minutes(30)},
                                                   {"b", now - absl::Hours(3)},
                                                   {"c", now - absl::Hours(2)}};
  const StaleSplit split = SplitStale({"d", "c", "b", "a"}, swept, now, absl::Hours(2));
  EXPECT_EQ(split.stale, (std::vector<std::string>{"d", "b"}));  // the order asked in
  EXPECT_EQ(split.fresh, (std::vector<std::string>{"c", "a"}));  // exactly 2 h: still fresh
  EXPECT_EQ(SplitStale({"a", "b"}, swept, now, absl::ZeroDuration()).stale,
            (std::vector<std::string>{"a", "b"}));
  EXPECT_TRUE(SplitStale({"a", "b", "c"}, swept, now, absl::Hours(4)).stale.empty());
}

TEST(ExploreConfigTest, RaisedRingsParseFromTheirTextAndBadOnesAreNamed) {
  absl::StatusOr<std::vector<ExploreConfig::RaisedRing>> rings =
      ParseRaisedRings("6/1.0/0.2,8/2/1.7");
  ASSERT_TRUE(rings.ok()) << rings.status();
  ASSERT_EQ(rings->size(), 2u);
  EXPECT_EQ((*rings)[1].views, 8);
  EXPECT_DOUBLE_EQ((*rings)[1].distance_m, 2.0);
  EXPECT_DOUBLE_EQ((*rings)[1].height_m, 1.7);
  EXPECT_EQ(RaisedRingsText(*rings), "6/1/0.2,8/2/1.7");
  EXPECT_TRUE(ParseRaisedRings("none")->empty());
  EXPECT_EQ(RaisedRingsText({}), "none");
  // The default's text parses back to the default.
  const ExploreConfig defaults;
  absl::StatusOr<std::vector<ExploreConfig::RaisedRing>> again =
      ParseRaisedRings(RaisedRingsText(defaults.raised_rings));
  ASSERT_TRUE(again.ok()) << again.status();
  ASSERT_EQ(again->size(), defaults.raised_rings.size());
  for (size_t i = 0; i < again->size(); ++i) {
    EXPECT_EQ((*again)[i].views, defaults.raised_rings[i].views);
    EXPECT_DOUBLE_EQ((*again)[i].height_m, defaults.raised_rings[i].height_m);
  }
  for (const char* bad : {"6/1.0", "6/1.0/0.2/4", "six/1/0.2", "6/1/0.2,8/x/1"}) {
    absl::StatusOr<std::vector<ExploreConfig::RaisedRing>> parsed = ParseRaisedRings(bad);
    ASSERT_FALSE(parsed.ok()) << bad;
    EXPECT_EQ(parsed.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_NE(parsed.status().message().find("VIEWS/DISTANCE_M/HEIGHT_M"), absl::string_view::npos);
  }
  ExploreConfig zero_views;
  zero_views.raised_rings = *ParseRaisedRings("0/1/0.2");
  EXPECT_FALSE(zero_views.Validate().ok());  // parses; Validate says what is wrong
}

TEST(EpisodeStoreTest, SavesListsAndMarksInterruptedEpisodes) {
  const std::string path = TempDb("episodes");
  {
    auto store = *EpisodeStore::Open(path);
    ASSERT_TRUE(store->Save(MakeEpisode("ep-1", v1::EPISODE_STATE_SUCCEEDED, 30)).ok());
    ASSERT_TRUE(store->Save(MakeEpisode("ep-2", v1::EPISODE_STATE_NAVIGATING, 10)).ok());
    v1::Episode updated = MakeEpisode("ep-2", v1::EPISODE_STATE_SCANNING, 10);
    updated.add_events()->set_state(v1::EPISODE_STATE_SCANNING);
    ASSERT_TRUE(store->Save(updated).ok());  // an upsert, not a second row
    auto list = store->List(10, v1::EPISODE_STATE_UNSPECIFIED);
    ASSERT_TRUE(list.ok());
    ASSERT_EQ(list->size(), 2u);
    EXPECT_EQ((*list)[0].id(), "ep-2");      // newest first
    EXPECT_EQ((*list)[0].events_size(), 0);  // summaries
    EXPECT_EQ(store->Get("ep-2")->events_size(), 2);
    EXPECT_EQ(store->List(10, v1::EPISODE_STATE_SUCCEEDED)->size(), 1u);
    EXPECT_EQ(store->List(1, v1::EPISODE_STATE_UNSPECIFIED)->size(), 1u);
    EXPECT_EQ(store->Get("ep-3").status().code(), absl::StatusCode::kNotFound);
  }
  // A new process: the episode that was running is over, and says why.
  auto store = *EpisodeStore::Open(path);
  EXPECT_EQ(*store->MarkInterrupted(), 1);
  const v1::Episode interrupted = *store->Get("ep-2");
  EXPECT_EQ(interrupted.state(), v1::EPISODE_STATE_FAILED);
  EXPECT_EQ(interrupted.failure_reason(), "interrupted");
  EXPECT_EQ(interrupted.events(interrupted.events_size() - 1).state(), v1::EPISODE_STATE_FAILED);
  EXPECT_EQ(store->Get("ep-1")->state(), v1::EPISODE_STATE_SUCCEEDED);
  EXPECT_EQ(*store->MarkInterrupted(), 0);
}

TEST(EpisodeStoreTest, KeepsTheLastMapAcrossARestart) {
  const std::string path = TempDb("robot_map");
  {
    auto store = *EpisodeStore::Open(path);
    absl::StatusOr<std::optional<v1::WaypointGraph>> none = store->LoadMap();
    ASSERT_TRUE(none.ok()) << none.status();
    EXPECT_FALSE(none->has_value());
    v1::WaypointGraph map;
    map.add_waypoints()->set_id("old");
    ASSERT_TRUE(store->SaveMap(map).ok());
    map.mutable_waypoints(0)->set_id("a");
    map.mutable_waypoints(0)->set_room("tool storage");
    map.add_waypoints()->set_id("b");
    ASSERT_TRUE(store->SaveMap(map).ok());  // replaces the first
  }
  auto store = *EpisodeStore::Open(path);
  absl::StatusOr<std::optional<v1::WaypointGraph>> map = store->LoadMap();
  ASSERT_TRUE(map.ok() && map->has_value());
  ASSERT_EQ((*map)->waypoints_size(), 2);
  EXPECT_EQ((*map)->waypoints(0).id(), "a");
  EXPECT_EQ((*map)->waypoints(0).room(), "tool storage");
}

TEST(EpisodeStoreTest, QueriesFilterAndPageNewestFirst) {
  auto store = *EpisodeStore::Open(TempDb("episode_pages"));
  // Three share a start second: the id breaks the tie, so no page repeats or skips one.
  for (const auto& [id, ago] : std::vector<std::pair<std::string, int>>{
           {"ep-a", 50}, {"ep-b", 40}, {"ep-c", 40}, {"ep-d", 40}, {"ep-e", 10}}) {
    v1::Episode e = MakeEpisode(id, v1::EPISODE_STATE_SUCCEEDED, ago);
    if (id == "ep-e") e.mutable_request()->set_target_label("bucket");
    ASSERT_TRUE(store->Save(e).ok());
  }
  std::vector<std::string> seen;
  EpisodeStore::Query query;
  query.limit = 2;
  while (true) {
    auto page = store->List(query);
    ASSERT_TRUE(page.ok()) << page.status();
    for (const v1::Episode& e : *page) seen.push_back(e.id());
    if (page->size() < 2) break;
    query.after_set = true;
    query.after_started = StartedSeconds(page->back());
    query.after_id = page->back().id();
  }
  EXPECT_EQ(seen, (std::vector<std::string>{"ep-e", "ep-d", "ep-c", "ep-b", "ep-a"}));
  EpisodeStore::Query bucket;
  bucket.target = "bucket";
  EXPECT_EQ(store->List(bucket)->size(), 1u);
  EpisodeStore::Query window;
  window.started_after = absl::ToUnixSeconds(absl::Now()) - 45;
  window.started_before = absl::ToUnixSeconds(absl::Now()) - 20;
  EXPECT_EQ(store->List(window)->size(), 3u);  // b, c, d
}

TEST(ObjectMemoryTest, PagesInIdOrder) {
  auto memory = *ObjectMemory::Open(TempDb("object_pages"));
  for (int i = 0; i < 5; ++i) {
    ASSERT_TRUE(memory->Record(At(i % 2 ? "hammer" : "bucket", "w1", 3.0 * i, 0, 0), 0.4).ok());
  }
  auto first = memory->List("", "", 0, 2);
  ASSERT_EQ(first->size(), 2u);
  auto rest = memory->List("", "", first->back().id, -1);
  ASSERT_EQ(rest->size(), 3u);
  EXPECT_GT(rest->front().id, first->back().id);
  EXPECT_EQ(memory->List("hammer", "", 0, -1)->size(), 2u);
}

// Reads are kept until the next write: every kind of write must be seen by the read after it.
TEST(ObjectMemoryTest, EveryWriteIsSeenByTheNextRead) {
  auto memory = *ObjectMemory::Open(TempDb("object_reads"));
  EXPECT_TRUE(memory->List()->empty());
  auto hammer = memory->Record(At("hammer", "w1", 0, 0, 1.0), 0.4);
  ASSERT_TRUE(hammer.ok());
  ASSERT_EQ(memory->List()->size(), 1u);
  EXPECT_EQ(memory->List()->front().sightings, 1);
  ASSERT_TRUE(memory->Record(At("hammer", "w2", 0.1, 0, 0.5), 0.4).ok());  // merges: an update
  EXPECT_EQ(memory->List()->front().sightings, 2);
  EXPECT_EQ(memory->List()->front().waypoint_id, "w2");
  EXPECT_EQ(memory->List("", "w2")->size(), 1u);
  ASSERT_TRUE(memory->Record(At("bucket", "w3", 5, 0, 1.0), 0.4).ok());
  EXPECT_EQ(memory->List()->size(), 2u);
  EXPECT_EQ(*memory->Forget({hammer->first.id}), 1);
  ASSERT_EQ(memory->List()->size(), 1u);
  EXPECT_EQ(memory->List()->front().label, "bucket");
  EXPECT_TRUE(memory->List("", "w2")->empty());
  EXPECT_EQ(*memory->Clear(), 1);
  EXPECT_TRUE(memory->List()->empty());
}

TEST(EpisodeStoreTest, EveryWriteIsSeenByTheNextRead) {
  const std::string path = TempDb("episode_reads");
  auto store = *EpisodeStore::Open(path);
  EXPECT_TRUE(store->List(10, v1::EPISODE_STATE_UNSPECIFIED)->empty());
  EXPECT_EQ(store->Get("ep-1").status().code(), absl::StatusCode::kNotFound);
  ASSERT_TRUE(store->Save(MakeEpisode("ep-1", v1::EPISODE_STATE_NAVIGATING, 10)).ok());
  EXPECT_EQ(store->Get("ep-1")->state(), v1::EPISODE_STATE_NAVIGATING);  // not the NOT_FOUND
  EXPECT_EQ(store->List(10, v1::EPISODE_STATE_UNSPECIFIED)->size(), 1u);
  ASSERT_TRUE(store->Save(MakeEpisode("ep-1", v1::EPISODE_STATE_SUCCEEDED, 10)).ok());
  EXPECT_EQ(store->Get("ep-1")->state(), v1::EPISODE_STATE_SUCCEEDED);
  EXPECT_EQ(store->List(10, v1::EPISODE_STATE_UNSPECIFIED)->front().state(),
            v1::EPISODE_STATE_SUCCEEDED);
  EXPECT_EQ(store->List(10, v1::EPISODE_STATE_NAVIGATING)->size(), 0u);
  ASSERT_TRUE(store->Save(MakeEpisode("ep-2", v1::EPISODE_STATE_SCANNING, 5)).ok());
  EXPECT_EQ(store->List(10, v1::EPISODE_STATE_UNSPECIFIED)->size(), 2u);
  EXPECT_EQ(*store->MarkInterrupted(), 1);
  EXPECT_EQ(store->Get("ep-2")->state(), v1::EPISODE_STATE_FAILED);
  EXPECT_EQ(store->List(10, v1::EPISODE_STATE_FAILED)->size(), 1u);
}

TEST(ReadCacheTest, AResultThatAWriteOvertookIsNotKept) {
  ReadCache<int> cache(2);
  std::mutex db;
  int queries = 0;
  auto query = [&]() -> absl::StatusOr<int> { return ++queries; };
  EXPECT_EQ(*cache.Read("a", db, query), 1);
  EXPECT_EQ(*cache.Read("a", db, query), 1);  // kept
  cache.Invalidate();
  EXPECT_EQ(*cache.Read("a", db, query), 2);
  // A read that began before a write: its result is dropped.
  const uint64_t before = cache.generation();
  cache.Invalidate();
  cache.Insert("b", before, 99);
  EXPECT_EQ(cache.Find("b"), nullptr);
  // Errors are not kept.
  EXPECT_FALSE(cache.Read("c", db, [] { return absl::StatusOr<int>(absl::UnavailableError("x")); })
                   .ok());
  EXPECT_EQ(cache.Find("c"), nullptr);
  // Past its capacity the cache starts over instead of growing.
  EXPECT_EQ(*cache.Read("a", db, query), 3);
  EXPECT_EQ(*cache.Read("b", db, query), 4);
  EXPECT_EQ(*cache.Read("d", db, query), 5);
  EXPECT_EQ(cache.Find("a"), nullptr);
  EXPECT_NE(cache.Find("d"), nullptr);
}

// Two orchestrators of one farm (two connections to one store) writing the same things at once:
// every look's update reads the memory and writes it back in one write transaction, so nothing
// is recorded twice and no sighting is lost.
TEST(ObjectMemoryTest, TwoWritersAtOnceNeitherDuplicateNorLoseAnything) {
  const std::string spec = TempDb("two-writers");
  absl::StatusOr<std::unique_ptr<ObjectMemory>> first = ObjectMemory::Open(spec);
  absl::StatusOr<std::unique_ptr<ObjectMemory>> second = ObjectMemory::Open(spec);
  ASSERT_TRUE(first.ok()) << first.status();
  ASSERT_TRUE(second.ok()) << second.status();
  const std::vector<std::tuple<std::string, double, double>> in_view = {
      {"bucket", 2.0, 0.0}, {"hose", 2.0, 0.4}, {"crate", 2.5, -0.4}, {"rake", 1.5, 0.2}};
  constexpr int kStops = 30;
  std::vector<absl::Status> errors;
  std::mutex errors_mu;
  auto writer = [&](ObjectMemory* memory, const std::string& waypoint) {
    for (int i = 0; i < kStops; ++i) {
      absl::Status status =
          memory->ApplyStop(OneFrame(*memory, {0, 0, 1}, in_view), waypoint, absl::Now(), {})
              .status();
      // The exploration's way in, too: a sighting merged into the one of its label nearby.
      if (status.ok()) status = memory->Record(At("barrow", waypoint, 6.0, 1.0, 2.0), 0.4).status();
      if (!status.ok()) {
        std::lock_guard<std::mutex> lock(errors_mu);
        errors.push_back(status);
      }
    }
  };
  std::thread a(writer, first->get(), "w1");
  std::thread b(writer, second->get(), "w1");
  a.join();
  b.join();
  for (const absl::Status& e : errors) ADD_FAILURE() << e;
  const std::vector<MemoryObject> objects = Objects(**first);
  ASSERT_EQ(objects.size(), in_view.size() + 1);
  for (const MemoryObject& o : objects) {
    EXPECT_EQ(o.sightings, 2 * kStops) << o.label;
    EXPECT_EQ(o.misses, 0) << o.label;
  }
  // On the shared engine what one wrote the other reads at once (no read kept from before the
  // other's write); a SQLite file has one orchestrator, whose reads are kept until it writes.
  if (OnPostgresql()) {
    ASSERT_TRUE((*second)->Forget({objects.front().id}).ok());
    EXPECT_EQ(Objects(**first).size(), in_view.size());
  }
}

TEST(ObjectMemoryTest, TheSchemaIsMigratedOnceAndItsVersionRecorded) {
  const std::string spec = TempDb("migrations");
  ASSERT_TRUE(ObjectMemory::Open(spec).ok());
  ASSERT_TRUE(EpisodeStore::Open(spec).ok());
  ASSERT_TRUE(LearnedStore::Open(spec).ok());
  // Opened again: nothing runs twice (a migration that did would fail on its own tables).
  ASSERT_TRUE(ObjectMemory::Open(spec).ok());
  ASSERT_TRUE(EpisodeStore::Open(spec).ok());
  absl::StatusOr<std::unique_ptr<store::Database>> db = store::Open(spec);
  ASSERT_TRUE(db.ok()) << db.status();
  EXPECT_EQ(*(*db)->SchemaVersion("object_memory"), 1);
  EXPECT_EQ(*(*db)->SchemaVersion("episodes"), 2);
  EXPECT_EQ(*(*db)->SchemaVersion("learned"), 1);
  EXPECT_EQ(*(*db)->SchemaVersion("never-made"), 0);
}

// Two orchestrators (two robots) on one store: each marks only its own episodes interrupted.
TEST(EpisodeStoreTest, ARestartMarksOnlyItsOwnEpisodesInterrupted) {
  const std::string spec = TempDb("owners");
  auto robot_a = *EpisodeStore::Open(spec, "spot-a:443");
  auto robot_b = *EpisodeStore::Open(spec, "spot-b:443");
  ASSERT_TRUE(robot_a->Save(MakeEpisode("ep-a", v1::EPISODE_STATE_SCANNING, 10)).ok());
  ASSERT_TRUE(robot_b->Save(MakeEpisode("ep-b", v1::EPISODE_STATE_SCANNING, 5)).ok());
  auto restarted_a = *EpisodeStore::Open(spec, "spot-a:443");
  EXPECT_EQ(*restarted_a->MarkInterrupted(), 1);
  EXPECT_EQ(robot_b->Get("ep-a")->state(), v1::EPISODE_STATE_FAILED);
  EXPECT_EQ(robot_b->Get("ep-b")->state(), v1::EPISODE_STATE_SCANNING);
}

TEST(StoreSpecTest, EnginesAreChosenByTheSpecAndPasswordsNeverShown) {
  EXPECT_EQ(store::ParseStoreSpec("sqlite:/var/lib/losae/o.db")->target, "/var/lib/losae/o.db");
  EXPECT_EQ(store::ParseStoreSpec("orchestrator.db")->engine, store::Engine::kSqlite);
  EXPECT_EQ(store::ParseStoreSpec("postgresql://losae@db:5432/farm")->engine,
            store::Engine::kPostgresql);
  EXPECT_EQ(store::ParseStoreSpec("postgres://db/farm")->engine, store::Engine::kPostgresql);
  for (const char* bad : {"", "sqlite:", "mysql://db/farm"}) {
    absl::StatusOr<store::StoreSpec> parsed = store::ParseStoreSpec(bad);
    EXPECT_EQ(parsed.status().code(), absl::StatusCode::kInvalidArgument) << bad;
  }
  EXPECT_EQ(store::RedactedStoreSpec("postgresql://losae:s3cret@db:5432/farm"),
            "postgresql://losae:***@db:5432/farm");
  EXPECT_EQ(store::RedactedStoreSpec("postgresql://db/farm?sslmode=require&password=s3cret"),
            "postgresql://db/farm?sslmode=require&password=***");
  absl::StatusOr<std::unique_ptr<store::Database>> unreadable =
      store::Open("postgresql://losae:s3cret@db/farm?no_such_option=1");
  EXPECT_EQ(unreadable.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_FALSE(absl::StrContains(unreadable.status().message(), "s3cret"));
}

// The server restarts under an open memory: calls meanwhile are UNAVAILABLE naming the server
// (not a crash, not a hang), and once it is back the same memory reconnects by itself with
// everything written before.
TEST(ObjectMemoryTest, AServerRestartIsUnavailableMeanwhileAndNothingWrittenBeforeIsLost) {
  if (!OnPostgresql()) GTEST_SKIP() << "a database server's restart";
  const std::string spec = TempDb("restart");
  auto memory = *ObjectMemory::Open(spec);
  ASSERT_TRUE(memory->Record(At("bucket", "w1", 2.0, 0.0, 1.0), 0.4).ok());
  ASSERT_TRUE(PostgresEnvironment::server->Stop().ok());
  absl::StatusOr<std::pair<MemoryObject, bool>> during =
      memory->Record(At("hose", "w1", 2.0, 0.4, 1.0), 0.4);
  EXPECT_EQ(during.status().code(), absl::StatusCode::kUnavailable) << during.status();
  EXPECT_TRUE(absl::StrContains(during.status().message(), "127.0.0.1:")) << during.status();
  EXPECT_EQ(memory->List().status().code(), absl::StatusCode::kUnavailable);
  ASSERT_TRUE(PostgresEnvironment::server->StartAgain().ok());
  absl::StatusOr<std::vector<MemoryObject>> after;
  const absl::Time deadline = absl::Now() + absl::Seconds(15);
  do {
    after = memory->List();
    if (!after.ok()) absl::SleepFor(absl::Milliseconds(200));
  } while (!after.ok() && absl::Now() < deadline);
  ASSERT_TRUE(after.ok()) << after.status();
  ASSERT_EQ(after->size(), 1u);
  EXPECT_EQ(after->front().label, "bucket");
  ASSERT_TRUE(memory->Record(At("hose", "w1", 2.0, 0.4, 1.0), 0.4).ok());
  EXPECT_EQ(Objects(*memory).size(), 2u);
}

// The server restarts while an episode ends: its last record waits in memory (Get returns it)
// and is written once the server is back, by the store's own retries; the episode ends in its right state, and nothing
// saved before is lost.
TEST(EpisodeStoreTest, AnEpisodeThatEndsWhileTheServerRestartsIsWrittenOnceItIsBack) {
  if (!OnPostgresql()) GTEST_SKIP() << "a database server's restart";
  const std::string spec = TempDb("episode-restart");
  auto store = *EpisodeStore::Open(spec, "spot-a:443");
  ASSERT_TRUE(store->Save(MakeEpisode("ep-before", v1::EPISODE_STATE_SUCCEEDED, 60)).ok());
  ASSERT_TRUE(store->Save(MakeEpisode("ep-1", v1::EPISODE_STATE_SCANNING, 10)).ok());
  ASSERT_TRUE(PostgresEnvironment::server->Stop().ok());
  const absl::Status during = store->Save(MakeEpisode("ep-1", v1::EPISODE_STATE_SUCCEEDED, 10));
  EXPECT_EQ(during.code(), absl::StatusCode::kUnavailable) << during;
  EXPECT_EQ(store->Get("ep-1")->state(), v1::EPISODE_STATE_SUCCEEDED);
  EXPECT_EQ(store->Unsaved(), 1);
  ASSERT_TRUE(PostgresEnvironment::server->StartAgain().ok());
  // Nothing calls the first store again: its retries write the record by themselves.
  auto other = *EpisodeStore::Open(spec, "spot-b:443");
  const absl::Time deadline = absl::Now() + absl::Seconds(15);
  while (other->Get("ep-1")->state() != v1::EPISODE_STATE_SUCCEEDED && absl::Now() < deadline)
    absl::SleepFor(absl::Milliseconds(200));
  EXPECT_EQ(other->Get("ep-1")->state(), v1::EPISODE_STATE_SUCCEEDED);
  EXPECT_EQ(store->Unsaved(), 0);
  EXPECT_EQ(other->Get("ep-before")->state(), v1::EPISODE_STATE_SUCCEEDED);
  EXPECT_EQ(other->List(10, v1::EPISODE_STATE_UNSPECIFIED)->size(), 2u);
}

}  // namespace
}  // namespace losae::orchestrator
