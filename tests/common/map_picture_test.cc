// The map pictures: decoded back with OpenCV, of the size asked for, with the episode drawn on
// the farm; sizes and maps that cannot be drawn are refused with the reason.
#include "common/mapviz/map_picture.h"

#include <cstdlib>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"

#include "gtest/gtest.h"
#include "opencv2/imgcodecs.hpp"

namespace losae::mapviz {
namespace {

// a (tool storage) — b (tool storage) — c, 10 m apart; a hammer at b.
v1::WaypointGraph Map() {
  v1::WaypointGraph map;
  const char* rooms[] = {"tool storage", "tool storage", ""};
  for (int i = 0; i < 3; ++i) {
    v1::Waypoint* w = map.add_waypoints();
    w->set_id(std::string(1, static_cast<char>('a' + i)));
    w->set_x(10.0 * i);
    w->set_room(rooms[i]);
  }
  for (const auto& [from, to] : {std::pair<const char*, const char*>{"a", "b"}, {"b", "c"}}) {
    v1::Edge* e = map.add_edges();
    e->set_from(from);
    e->set_to(to);
  }
  return map;
}

std::vector<v1::SeenObject> Objects() {
  v1::SeenObject hammer;
  hammer.set_id("o1");
  hammer.set_label("hammer");
  hammer.set_waypoint_id("b");
  hammer.mutable_position()->set_x(10.5);
  return {hammer};
}

cv::Mat Decode(const std::string& png) {
  const std::vector<uint8_t> bytes(png.begin(), png.end());
  return cv::imdecode(bytes, cv::IMREAD_COLOR);
}

// Pixels of this BGR colour, give or take anti-aliasing.
int Count(const cv::Mat& image, cv::Vec3b colour) {
  int n = 0;
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) n += image.at<cv::Vec3b>(y, x) == colour;
  }
  return n;
}

TEST(MapPictureTest, AnEpisodeIsDrawnAtTheSizeAskedFor) {
  v1::Episode episode;
  episode.set_start_waypoint_id("a");
  episode.mutable_request()->set_target_label("nails");
  episode.set_state(v1::EPISODE_STATE_SUCCEEDED);
  episode.add_stops()->set_waypoint_id("b");
  episode.set_found(true);
  episode.mutable_found_position()->set_x(10.8);
  v1::ScoredObject* p = episode.add_distribution();
  p->set_object_id("o1");
  p->set_probability(1.0);
  for (const PictureSize size : {PictureSize{1100, 800}, PictureSize{320, 240}}) {
    absl::StatusOr<std::string> png = DrawEpisodePng(Map(), "tiny", episode, Objects(), size);
    ASSERT_TRUE(png.ok()) << png.status();
    const cv::Mat image = Decode(*png);
    ASSERT_FALSE(image.empty());
    EXPECT_EQ(image.cols, size.width);
    EXPECT_EQ(image.rows, size.height);
    // The path walked (BGR 200, 90, 20) and the likely hammer (red) are on it.
    EXPECT_GT(Count(image, {200, 90, 20}), 10) << size.width;
    EXPECT_GT(Count(image, {0, 60, 255}), 4) << size.width;
  }
}

// A crowded farm: a 6 x 4 grid of waypoints 4 m apart, three objects at each (72), whose labels
// would all collide if drawn where they stand.
v1::WaypointGraph Grid() {
  v1::WaypointGraph map;
  for (int i = 0; i < 24; ++i) {
    v1::Waypoint* w = map.add_waypoints();
    w->set_id(absl::StrCat("w", i));
    w->set_x(4.0 * (i % 6));
    w->set_y(4.0 * (i / 6));
    w->set_room(i % 6 < 3 ? "wash station" : "machine shed");
    if (i % 6 > 0) {
      v1::Edge* e = map.add_edges();
      e->set_from(absl::StrCat("w", i - 1));
      e->set_to(w->id());
    }
  }
  return map;
}

std::vector<v1::SeenObject> Crowd() {
  std::vector<v1::SeenObject> objects;
  const char* labels[] = {"wheelbarrow", "bucket", "garden hose"};
  for (int i = 0; i < 72; ++i) {
    v1::SeenObject o;
    o.set_id(absl::StrCat("o", i + 1));
    o.set_label(labels[i % 3]);
    o.set_waypoint_id(absl::StrCat("w", i / 3));
    o.mutable_position()->set_x(4.0 * ((i / 3) % 6) + 0.4 * (i % 3));
    o.mutable_position()->set_y(4.0 * ((i / 3) / 6) + 0.3);
    objects.push_back(o);
  }
  return objects;
}

bool Overlap(const PlacedText& a, const PlacedText& b) {
  return a.x < b.x + b.width && b.x < a.x + a.width && a.y < b.y + b.height && b.y < a.y + a.height;
}

// What a worker reads on a tablet, from 400 to 1200 pixels: every text inside the picture, none
// over another (the legend's rows and the title too), none below the legible size, the legend in
// the picture; and the colours follow the probability: the second likeliest object (a quarter of
// the likeliest) is warm, nothing like the objects the belief gives nothing.
TEST(MapPictureTest, TextIsLegibleAndApartAndColoursFollowTheProbability) {
  v1::Episode episode;
  episode.set_start_waypoint_id("w0");
  episode.mutable_request()->set_target_label("work gloves");
  episode.set_state(v1::EPISODE_STATE_SUCCEEDED);
  episode.set_found(true);
  episode.mutable_found_position()->set_x(8.2);
  episode.mutable_found_position()->set_y(4.3);
  const std::vector<std::pair<std::string, double>> belief = {
      {"o10", 0.40}, {"o20", 0.10}, {"o30", 0.05}, {"o40", 0.02}};
  for (const auto& [id, p] : belief) {
    v1::ScoredObject* s = episode.add_distribution();
    s->set_object_id(id);
    s->set_probability(p);
  }
  for (const PictureSize size : {PictureSize{400, 300}, PictureSize{600, 450}, PictureSize{800, 600},
                                 PictureSize{1200, 900}, PictureSize{400, 800}}) {
    for (bool farm : {false, true}) {
      PictureLayout layout;
      absl::StatusOr<std::string> png =
          farm ? DrawFarmPng(Grid(), "grid", Crowd(), size, &layout)
               : DrawEpisodePng(Grid(), "grid", episode, Crowd(), size, &layout);
      ASSERT_TRUE(png.ok()) << png.status();
      const cv::Mat image = Decode(*png);
      const std::string where = absl::StrCat(size.width, "x", size.height, farm ? " farm" : "");
      // To look at them: LOSAE_TEST_PICTURES=DIR writes each picture there.
      if (const char* dir = std::getenv("LOSAE_TEST_PICTURES")) {
        std::ofstream(absl::StrCat(dir, "/", size.width, "x", size.height, farm ? "-farm" : "",
                                   ".png"))
            << *png;
      }
      std::vector<PlacedText> all = layout.texts;
      all.push_back(layout.title);
      EXPECT_GE(layout.texts.size(), 4u) << where;
      for (size_t i = 0; i < all.size(); ++i) {
        const PlacedText& t = all[i];
        EXPECT_GE(t.scale, 0.4) << where << " " << t.text;
        EXPECT_GE(t.x, 0) << where << " " << t.text;
        EXPECT_GE(t.y, 0) << where << " " << t.text;
        EXPECT_LE(t.x + t.width, image.cols) << where << " " << t.text;
        EXPECT_LE(t.y + t.height, image.rows) << where << " " << t.text;
        for (size_t j = i + 1; j < all.size(); ++j)
          EXPECT_FALSE(Overlap(t, all[j])) << where << ": " << t.text << " / " << all[j].text;
      }
      const PlacedText& legend = layout.legend;
      EXPECT_GE(legend.x, 0) << where;
      EXPECT_LE(legend.x + legend.width, image.cols) << where;
      EXPECT_LE(legend.y + legend.height, image.rows) << where;
      EXPECT_FALSE(Overlap(legend, layout.title)) << where;
      if (farm) continue;
      std::map<std::string, cv::Vec3b> colour;  // BGR at each object's square
      for (const PlacedObject& o : layout.objects) colour[o.id] = image.at<cv::Vec3b>(o.y, o.x);
      const cv::Vec3b likeliest = colour["o10"], second = colour["o20"], nothing = colour["o70"];
      EXPECT_GT(likeliest[2], 240) << where;  // red
      EXPECT_LT(likeliest[0], 40) << where;
      EXPECT_GT(second[2], 200) << where;  // warm: red high, blue low
      EXPECT_LT(second[0], 100) << where;
      EXPECT_GT(nothing[0], 150) << where;  // pale blue-grey
      // The likely ones are named with their probability.
      bool named = false;
      for (const PlacedText& t : layout.texts) named |= t.text == "wheelbarrow 40%";
      EXPECT_TRUE(named) << where;
    }
  }
}

TEST(MapPictureTest, TheFarmShowsTheRememberedObjects) {
  absl::StatusOr<std::string> png = DrawFarmPng(Map(), "", Objects(), {640, 480});
  ASSERT_TRUE(png.ok()) << png.status();
  const cv::Mat image = Decode(*png);
  EXPECT_EQ(image.cols, 640);
  EXPECT_EQ(image.rows, 480);
  // Nothing but the farm: a blank map differs from one with the hammer.
  absl::StatusOr<std::string> empty = DrawFarmPng(Map(), "", {}, {640, 480});
  ASSERT_TRUE(empty.ok());
  EXPECT_NE(*png, *empty);
}

TEST(MapPictureTest, SizesAreBoundedAndAnEmptyMapIsRefused) {
  EXPECT_EQ(CheckSize(0, 0)->width, 1100);
  EXPECT_EQ(CheckSize(0, 0)->height, 800);
  EXPECT_EQ(CheckSize(550, 0)->height, 400) << "the default's aspect";
  EXPECT_EQ(CheckSize(0, 400)->width, 550);
  // The aspect cannot be kept within 64..4096: refused, saying what can be given.
  const absl::Status too_high = CheckSize(0, 4096).status();
  EXPECT_EQ(too_high.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(too_high.message().find("a height of at most 2978"), absl::string_view::npos)
      << too_high;
  EXPECT_EQ(CheckSize(0, 2978)->width, 4094);
  EXPECT_EQ(CheckSize(64, 0).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(CheckSize(88, 0)->height, 64);
  EXPECT_EQ(CheckSize(4096, 4096)->width, 4096);
  const absl::Status too_wide = CheckSize(4097, 100).status();
  EXPECT_EQ(too_wide.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(too_wide.message().find("width"), absl::string_view::npos) << too_wide;
  EXPECT_EQ(CheckSize(100, -1).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(CheckSize(100, 10).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(DrawFarmPng(v1::WaypointGraph(), "", {}, {}).status().code(),
            absl::StatusCode::kFailedPrecondition);
}

}  // namespace
}  // namespace losae::mapviz
