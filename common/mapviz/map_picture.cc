#include "common/mapviz/map_picture.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <optional>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "common/hashing/fnv1a.h"
#include "opencv2/imgcodecs.hpp"
#include "opencv2/imgproc.hpp"

namespace losae::mapviz {
namespace {

const cv::Scalar kEdge(200, 200, 200), kWaypoint(90, 90, 90), kPlanned(0, 150, 255),
    kWalked(200, 90, 20), kStart(40, 170, 40), kFound(0, 200, 255), kText(40, 40, 40);

// Blue (unlikely) to red (likely), BGR.
cv::Scalar Heat(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return cv::Scalar(255 * (1 - t), 60, 255 * t);
}

const std::vector<cv::Scalar>& RoomColours() {
  static const std::vector<cv::Scalar> colours = {{236, 225, 205}, {205, 235, 215}, {215, 215, 245},
                                                  {240, 220, 240}, {210, 240, 245}, {225, 235, 200},
                                                  {235, 215, 200}, {220, 225, 230}};
  return colours;
}

// One colour per label, the same in every picture.
cv::Scalar LabelColour(const std::string& label) {
  const uint64_t h = hashing::Fnv1a(label);
  return cv::Scalar(40 + static_cast<double>(h & 0x9f), 40 + static_cast<double>((h >> 8) & 0x9f),
                    40 + static_cast<double>((h >> 16) & 0x9f));
}

// The farm drawn to fit the picture beside a legend: rooms, edges, waypoints, a title; and where a
// map point lands.
class Canvas {
 public:
  Canvas(const v1::WaypointGraph& map, PictureSize size)
      : image_(size.height, size.width, CV_8UC3, cv::Scalar(250, 250, 250)),
        unit_(std::min(size.width / 1100.0, size.height / 800.0)),
        legend_(static_cast<int>(260 * unit_)),
        margin_(std::max(8, static_cast<int>(50 * unit_))) {
    double min_x = 1e18, min_y = 1e18, max_x = -1e18, max_y = -1e18;
    for (const v1::Waypoint& w : map.waypoints()) {
      min_x = std::min(min_x, w.x()), max_x = std::max(max_x, w.x());
      min_y = std::min(min_y, w.y()), max_y = std::max(max_y, w.y());
    }
    min_x_ = min_x, min_y_ = min_y;
    const int title = static_cast<int>(40 * unit_);
    scale_ = std::min((size.width - legend_ - 2 * margin_) / std::max(1.0, max_x - min_x),
                      (size.height - title - 2 * margin_) / std::max(1.0, max_y - min_y));
    scale_ = std::max(scale_, 1e-3);
    for (const v1::Waypoint& w : map.waypoints()) where_[w.id()] = At(w.x(), w.y());
  }

  cv::Mat& image() { return image_; }
  double unit() const { return unit_; }
  double scale() const { return scale_; }
  cv::Point At(double x, double y) const {
    return cv::Point(margin_ + static_cast<int>((x - min_x_) * scale_),
                     image_.rows - margin_ - static_cast<int>((y - min_y_) * scale_));
  }
  // The waypoint's point; nullopt for one the map does not have.
  std::optional<cv::Point> Waypoint(const std::string& id) const {
    auto it = where_.find(id);
    if (it == where_.end()) return std::nullopt;
    return it->second;
  }
  void Text(const std::string& text, cv::Point at, double size) {
    cv::putText(image_, text, at, cv::FONT_HERSHEY_SIMPLEX, size * unit_, kText, 1, cv::LINE_AA);
  }

  void DrawFarm(const v1::WaypointGraph& map) {
    std::map<std::string, std::vector<cv::Point>> rooms;
    for (const v1::Waypoint& w : map.waypoints()) {
      if (!w.room().empty()) rooms[w.room()].push_back(where_[w.id()]);
    }
    size_t colour = 0;
    for (const auto& [room, members] : rooms) {
      const cv::Scalar c = RoomColours()[colour++ % RoomColours().size()];
      cv::Point2d centre;
      for (const cv::Point& p : members) {
        cv::circle(image_, p, static_cast<int>(std::max(14.0 * unit_, 2.2 * scale_)), c, cv::FILLED,
                   cv::LINE_AA);
        centre += cv::Point2d(p);
      }
      centre *= 1.0 / static_cast<double>(members.size());
      Text(room,
           cv::Point(static_cast<int>(centre.x - 30 * unit_),
                     static_cast<int>(centre.y - 18 * unit_)),
           0.4);
    }
    for (const v1::Edge& e : map.edges()) {
      const std::optional<cv::Point> a = Waypoint(e.from()), b = Waypoint(e.to());
      if (a && b) cv::line(image_, *a, *b, kEdge, std::max(1, static_cast<int>(2 * unit_)));
    }
    for (const auto& [id, p] : where_) cv::circle(image_, p, 3, kWaypoint, cv::FILLED, cv::LINE_AA);
  }

  void Title(const std::string& title) {
    Text(title, cv::Point(margin_, std::max(12, static_cast<int>(28 * unit_))), 0.6);
  }

  // A legend box on the right, `entries` rows.
  void BeginLegend(int entries) {
    const int x = image_.cols - legend_ + static_cast<int>(5 * unit_);
    const int top = static_cast<int>(45 * unit_), row = static_cast<int>(26 * unit_);
    const cv::Point a(x, top), b(image_.cols - static_cast<int>(10 * unit_), top + row * entries);
    cv::rectangle(image_, a, b, cv::Scalar(255, 255, 255), cv::FILLED);
    cv::rectangle(image_, a, b, kEdge, 1);
    legend_x_ = x + static_cast<int>(5 * unit_);
    legend_y_ = static_cast<int>(70 * unit_);
  }
  void Entry(const std::function<void(cv::Point)>& swatch, const std::string& text) {
    swatch(cv::Point(legend_x_ + static_cast<int>(10 * unit_), legend_y_));
    Text(text,
         cv::Point(legend_x_ + static_cast<int>(30 * unit_),
                   legend_y_ + static_cast<int>(5 * unit_)),
         0.45);
    legend_y_ += static_cast<int>(26 * unit_);
  }
  int Px(double pixels_at_default_size) const {
    return std::max(1, static_cast<int>(pixels_at_default_size * unit_));
  }

  absl::StatusOr<std::string> Png() const {
    std::vector<uint8_t> png;
    try {
      if (!cv::imencode(".png", image_, png))
        return absl::InternalError("the picture could not be encoded as PNG");
    } catch (const cv::Exception& e) {
      return absl::InternalError(absl::StrCat("the picture could not be encoded: ", e.what()));
    }
    return std::string(png.begin(), png.end());
  }

 private:
  cv::Mat image_;
  double unit_;
  int legend_, margin_;
  double scale_ = 1, min_x_ = 0, min_y_ = 0;
  std::map<std::string, cv::Point> where_;
  int legend_x_ = 0, legend_y_ = 0;
};

absl::Status CheckMap(const v1::WaypointGraph& map) {
  if (map.waypoints_size() == 0)
    return absl::FailedPreconditionError("the map has no waypoint: nothing to draw");
  return absl::OkStatus();
}

void Square(cv::Mat& image, cv::Point p, int half, const cv::Scalar& colour) {
  cv::rectangle(image, p - cv::Point(half, half), p + cv::Point(half, half), colour, cv::FILLED);
}

}  // namespace

absl::StatusOr<PictureSize> CheckSize(int width, int height) {
  const PictureSize fallback;
  if (width == 0 && height == 0) return fallback;
  for (const auto& [name, value] :
       {std::pair<const char*, int>{"width", width}, {"height", height}}) {
    if (value != 0 && (value < kMinSide || value > kMaxSide)) {
      return absl::InvalidArgumentError(
          absl::StrFormat("%s must be within %d..%d pixels (0: %d), got %d", name, kMinSide,
                          kMaxSide, name[0] == 'w' ? fallback.width : fallback.height, value));
    }
  }
  PictureSize size{width, height};
  // One side given: the other keeps the default's aspect, or the request says what it can give.
  const auto other = [&](int given, const char* given_name, const char* other_name, int num,
                         int den) -> absl::StatusOr<int> {
    const int side = given * num / den;
    if (side >= kMinSide && side <= kMaxSide) return side;
    const int bound = side > kMaxSide ? kMaxSide * den / num : (kMinSide * den + num - 1) / num;
    return absl::InvalidArgumentError(absl::StrFormat(
        "%s %d with %s 0 makes the %s %d to keep the map's aspect (%d:%d), outside %d..%d: give "
        "both sides, or a %s %s %d",
        given_name, given, other_name, other_name, side, fallback.width, fallback.height, kMinSide,
        kMaxSide, given_name, side > kMaxSide ? "of at most" : "of at least", bound));
  };
  if (width == 0) {
    absl::StatusOr<int> w = other(height, "height", "width", fallback.width, fallback.height);
    if (!w.ok()) return w.status();
    size.width = *w;
  }
  if (height == 0) {
    absl::StatusOr<int> h = other(width, "width", "height", fallback.height, fallback.width);
    if (!h.ok()) return h.status();
    size.height = *h;
  }
  return size;
}

v1::WaypointGraph MapOfWorld(const world::World& world) {
  v1::WaypointGraph map;
  std::map<std::string, std::string> room_of;
  for (const auto& [room, members] : world::RoomMembership(world)) {
    for (const std::string& id : members) room_of[id] = room;
  }
  for (const world::Waypoint& w : world.waypoints) {
    v1::Waypoint* out = map.add_waypoints();
    out->set_id(w.id);
    out->set_x(w.x);
    out->set_y(w.y);
    out->set_room(room_of[w.id]);
  }
  for (const world::Edge& e : world.edges) {
    v1::Edge* out = map.add_edges();
    out->set_from(e.from);
    out->set_to(e.to);
    if (e.length.has_value()) out->set_length(*e.length);
  }
  return map;
}

absl::StatusOr<std::string> DrawEpisodePng(const v1::WaypointGraph& map,
                                           const std::string& farm_name, const v1::Episode& episode,
                                           const std::vector<v1::SeenObject>& objects,
                                           PictureSize size) {
  if (absl::Status ok = CheckMap(map); !ok.ok()) return ok;
  Canvas canvas(map, size);
  cv::Mat& image = canvas.image();
  canvas.DrawFarm(map);
  std::vector<world::GraphNodeSpec> nodes;
  std::vector<world::GraphEdgeSpec> edges;
  for (const v1::Waypoint& w : map.waypoints()) nodes.push_back({w.id(), w.x(), w.y()});
  for (const v1::Edge& e : map.edges()) {
    edges.push_back(
        {e.from(), e.to(), e.has_length() ? std::optional<double>(e.length()) : std::nullopt});
  }
  absl::StatusOr<world::WaypointGraph> graph = world::WaypointGraph::Create(nodes, edges);
  if (!graph.ok()) return graph.status();
  const auto point = [&](const std::string& id) {
    return canvas.Waypoint(id).value_or(canvas.At(0, 0));
  };

  // The first plan's route, stop to stop.
  if (episode.plans_size() > 0) {
    std::vector<cv::Point> route = {point(episode.start_waypoint_id())};
    for (const v1::PlannedStop& stop : episode.plans(0).stops()) {
      for (const std::string& id : stop.route()) route.push_back(point(id));
      route.push_back(point(stop.waypoint_id()));
    }
    cv::polylines(image, route, false, kPlanned, 1, cv::LINE_AA);
  }
  // The walk: geodesic routes between the stops in the order visited, then up to the target.
  std::vector<cv::Point> walked;
  std::string from = episode.start_waypoint_id();
  auto walk_to = [&](const std::string& to) {
    const std::optional<int> a = graph->IndexOf(from), b = graph->IndexOf(to);
    if (!a || !b) return;
    for (int node : graph->From(*a).RouteTo(*b)) walked.push_back(point(graph->id(node)));
    from = to;
  };
  walked.push_back(point(from));
  for (const v1::StopResult& s : episode.stops()) {
    if (!s.skipped()) walk_to(s.waypoint_id());
  }
  if (episode.found())
    walked.push_back(canvas.At(episode.found_position().x(), episode.found_position().y()));
  cv::polylines(image, walked, false, kWalked, canvas.Px(3), cv::LINE_AA);

  // Objects by probability (the distribution's share of each object).
  std::map<std::string, double> probability;
  double top = 1e-12;
  for (const v1::ScoredObject& s : episode.distribution()) {
    probability[s.object_id()] += s.probability();
    top = std::max(top, s.probability());
  }
  for (const v1::SeenObject& o : objects) {
    const cv::Point p = canvas.At(o.position().x(), o.position().y());
    const double share = probability.count(o.id()) ? probability[o.id()] / top : 0;
    Square(image, p, canvas.Px(4), Heat(share));
    if (share > 0.5) canvas.Text(o.label(), p + cv::Point(canvas.Px(6), canvas.Px(4)), 0.35);
  }
  if (std::optional<cv::Point> start = canvas.Waypoint(episode.start_waypoint_id()))
    cv::drawMarker(image, *start, kStart, cv::MARKER_TRIANGLE_UP, canvas.Px(18), canvas.Px(3));
  if (episode.found()) {
    const cv::Point found = canvas.At(episode.found_position().x(), episode.found_position().y());
    cv::drawMarker(image, found, kFound, cv::MARKER_STAR, canvas.Px(22), canvas.Px(3));
    canvas.Text(episode.request().target_label(), found + cv::Point(canvas.Px(10), -canvas.Px(10)),
                0.5);
  }

  const std::string state = v1::EpisodeState_Name(episode.state()).substr(14);
  canvas.Title(absl::StrFormat("%s%sfind the %s (%s%s) - %s, %.1f m, %d stops", farm_name,
                               farm_name.empty() ? "" : ": ", episode.request().target_label(),
                               episode.request().method(),
                               episode.request().replan() ? "+replan" : "", state,
                               episode.distance_walked(), episode.stops_size()));
  const int u = canvas.Px(1);
  canvas.BeginLegend(9);
  canvas.Entry([&](cv::Point p) { cv::circle(image, p, 4 * u, kWaypoint, cv::FILLED); },
               "waypoint");
  canvas.Entry(
      [&](cv::Point p) {
        cv::line(image, p - cv::Point(10 * u, 0), p + cv::Point(10 * u, 0), kEdge, 2 * u);
      },
      "edge");
  canvas.Entry([&](cv::Point p) { cv::circle(image, p, 9 * u, RoomColours()[0], cv::FILLED); },
               "room");
  canvas.Entry([&](cv::Point p) { Square(image, p, 4 * u, Heat(1)); }, "object, likely");
  canvas.Entry([&](cv::Point p) { Square(image, p, 4 * u, Heat(0)); }, "object, unlikely");
  canvas.Entry(
      [&](cv::Point p) {
        cv::line(image, p - cv::Point(10 * u, 0), p + cv::Point(10 * u, 0), kPlanned, 1);
      },
      "planned route");
  canvas.Entry(
      [&](cv::Point p) {
        cv::line(image, p - cv::Point(10 * u, 0), p + cv::Point(10 * u, 0), kWalked, 3 * u);
      },
      "path walked");
  canvas.Entry(
      [&](cv::Point p) { cv::drawMarker(image, p, kStart, cv::MARKER_TRIANGLE_UP, 14 * u, 2 * u); },
      "start");
  canvas.Entry(
      [&](cv::Point p) { cv::drawMarker(image, p, kFound, cv::MARKER_STAR, 16 * u, 2 * u); },
      "target found");
  return canvas.Png();
}

absl::StatusOr<std::string> DrawFarmPng(const v1::WaypointGraph& map, const std::string& farm_name,
                                        const std::vector<v1::SeenObject>& objects,
                                        PictureSize size) {
  if (absl::Status ok = CheckMap(map); !ok.ok()) return ok;
  Canvas canvas(map, size);
  cv::Mat& image = canvas.image();
  canvas.DrawFarm(map);
  std::map<std::string, int> count;
  for (const v1::SeenObject& o : objects) {
    const cv::Point p = canvas.At(o.position().x(), o.position().y());
    Square(image, p, canvas.Px(4), LabelColour(o.label()));
    canvas.Text(o.label(), p + cv::Point(canvas.Px(6), canvas.Px(4)), 0.35);
    ++count[o.label()];
  }
  canvas.Title(absl::StrFormat("%s%sremembered objects: %d of %d kinds", farm_name,
                               farm_name.empty() ? "" : ": ", static_cast<int>(objects.size()),
                               static_cast<int>(count.size())));
  const int u = canvas.Px(1);
  canvas.BeginLegend(3);
  canvas.Entry([&](cv::Point p) { cv::circle(image, p, 4 * u, kWaypoint, cv::FILLED); },
               "waypoint");
  canvas.Entry([&](cv::Point p) { cv::circle(image, p, 9 * u, RoomColours()[0], cv::FILLED); },
               "room");
  canvas.Entry([&](cv::Point p) { Square(image, p, 4 * u, LabelColour("object")); },
               "object (colour by label)");
  return canvas.Png();
}

}  // namespace losae::mapviz
