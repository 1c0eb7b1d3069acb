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

// Pale blue-grey (about nothing) through yellow and orange to red (the likeliest), BGR; `t` is
// an object's probability over the likeliest one's, on a square-root scale so that the second and
// third likeliest are warm too, not a shade away from nothing.
cv::Scalar Heat(double t) {
  t = std::sqrt(std::clamp(t, 0.0, 1.0));
  static const std::pair<double, cv::Scalar> kStops[] = {{0.0, {210, 180, 160}},
                                                         {0.4, {60, 200, 250}},
                                                         {0.7, {0, 140, 255}},
                                                         {1.0, {0, 60, 255}}};
  for (size_t i = 1; i < std::size(kStops); ++i) {
    if (t > kStops[i].first) continue;
    const double f = (t - kStops[i - 1].first) / (kStops[i].first - kStops[i - 1].first);
    return kStops[i - 1].second * (1 - f) + kStops[i].second * f;
  }
  return kStops[std::size(kStops) - 1].second;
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

void Square(cv::Mat& image, cv::Point p, int half, const cv::Scalar& colour) {
  cv::rectangle(image, p - cv::Point(half, half), p + cv::Point(half, half), colour, cv::FILLED);
}

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
// A room is drawn as discs of this radius about its waypoints.
constexpr double kRoomRadiusM = 2.2;
// Below this scale Hershey text is not read on a tablet (about 9 pixels high).
constexpr double kMinTextScale = 0.4;

// The farm drawn to fit the picture beside (or, on a narrow picture, under) a legend sized to its
// text: rooms, edges, waypoints, a title; where a map point lands; text placed where it overlaps
// no other.
class Canvas {
 public:
  Canvas(const v1::WaypointGraph& map, PictureSize size, std::vector<std::string> legend)
      : image_(size.height, size.width, CV_8UC3, cv::Scalar(250, 250, 250)),
        unit_(std::min(size.width / 1100.0, size.height / 800.0)),
        margin_(std::max(8, static_cast<int>(40 * unit_))),
        legend_texts_(std::move(legend)) {
    title_height_ = TextSize("Ag", TitleScale()).height + 2 * Px(12);
    // The legend: a swatch and the widest text a row, right of the map when that leaves the map
    // two thirds of the width, else under it in as many columns as fit.
    int widest = 0;
    for (const std::string& text : legend_texts_) {
      widest = std::max(widest, TextSize(text, LegendScale()).width);
    }
    row_ = std::max(Px(26), TextSize("Ag", LegendScale()).height + Px(10));
    swatch_ = std::max(Px(30), 24);
    const int legend_width = swatch_ + widest + 2 * Px(10);
    const int entries = static_cast<int>(legend_texts_.size());
    if (legend_width <= size.width / 3) {
      legend_ = cv::Rect(size.width - legend_width - Px(8), title_height_, legend_width,
                         row_ * entries + Px(10));
      map_area_ = cv::Rect(margin_, title_height_ + margin_ / 2,
                           legend_.x - 2 * margin_, size.height - title_height_ - 3 * margin_ / 2);
    } else {
      columns_ = std::clamp((size.width - 2 * Px(8)) / std::max(1, legend_width), 1,
                            std::max(1, entries));
      const int rows = (entries + columns_ - 1) / columns_;
      legend_ = cv::Rect(Px(8), size.height - rows * row_ - Px(14), columns_ * legend_width,
                         rows * row_ + Px(10));
      map_area_ = cv::Rect(margin_, title_height_ + margin_ / 2, size.width - 2 * margin_,
                           legend_.y - title_height_ - margin_);
    }
    column_width_ = legend_width;
    map_area_.width = std::max(map_area_.width, 1);
    map_area_.height = std::max(map_area_.height, 1);
    double min_x = 1e18, min_y = 1e18, max_x = -1e18, max_y = -1e18;
    for (const v1::Waypoint& w : map.waypoints()) {
      min_x = std::min(min_x, w.x()), max_x = std::max(max_x, w.x());
      min_y = std::min(min_y, w.y()), max_y = std::max(max_y, w.y());
    }
    // The rooms' discs (kRoomRadiusM about each waypoint) stay inside the map's area too.
    min_x -= kRoomRadiusM, min_y -= kRoomRadiusM, max_x += kRoomRadiusM, max_y += kRoomRadiusM;
    min_x_ = min_x, min_y_ = min_y;
    scale_ = std::min(map_area_.width / std::max(1.0, max_x - min_x),
                      map_area_.height / std::max(1.0, max_y - min_y));
    scale_ = std::max(scale_, 1e-3);
    for (const v1::Waypoint& w : map.waypoints()) where_[w.id()] = At(w.x(), w.y());
    taken_.push_back(legend_);
  }

  cv::Mat& image() { return image_; }
  double scale() const { return scale_; }
  const PictureLayout& layout() const { return layout_; }
  // A remembered object's square, at its map position; no label covers it.
  void Object(const v1::SeenObject& o, const cv::Scalar& colour) {
    const cv::Point p = At(o.position().x(), o.position().y());
    const int half = Px(4);
    Square(image_, p, half, colour);
    taken_.push_back(cv::Rect(p.x - half, p.y - half, 2 * half + 1, 2 * half + 1));
    layout_.objects.push_back({o.id(), p.x, p.y});
  }
  cv::Point At(double x, double y) const {
    return cv::Point(map_area_.x + static_cast<int>((x - min_x_) * scale_),
                     map_area_.y + map_area_.height - static_cast<int>((y - min_y_) * scale_));
  }
  // The waypoint's point; nullopt for one the map does not have.
  std::optional<cv::Point> Waypoint(const std::string& id) const {
    auto it = where_.find(id);
    if (it == where_.end()) return std::nullopt;
    return it->second;
  }
  int Px(double pixels_at_default_size) const {
    return std::max(1, static_cast<int>(pixels_at_default_size * unit_));
  }
  double LabelScale() const { return std::max(0.35 * unit_, kMinTextScale); }

  // `text` next to `anchor` (right, left, above or below it) where it overlaps no text placed
  // before, the legend or the title, inside the picture; false when there is no such place (the
  // text is then left out: a crowded corner shows its likeliest labels, not a smear).
  bool Label(const std::string& text, cv::Point anchor, double scale,
             const cv::Scalar& colour = cv::Scalar(40, 40, 40)) {
    int descent = 0;
    const cv::Size size = cv::getTextSize(text, kFont, scale, 1, &descent);
    const int width = size.width + 2, height = size.height + descent + 2;
    // Clear of the anchor's own square (and a little more).
    const int gap = Px(4) + 4;
    const cv::Point corners[] = {{anchor.x + gap, anchor.y - height / 2},
                                 {anchor.x - gap - width, anchor.y - height / 2},
                                 {anchor.x - width / 2, anchor.y - gap - height},
                                 {anchor.x - width / 2, anchor.y + gap}};
    const cv::Rect picture(0, title_height_, image_.cols, image_.rows - title_height_);
    for (const cv::Point& corner : corners) {
      const cv::Rect box(corner.x, corner.y, width, height);
      if ((box & picture) != box) continue;
      if (std::any_of(taken_.begin(), taken_.end(),
                      [&](const cv::Rect& r) { return (r & box).area() > 0; }))
        continue;
      cv::putText(image_, text, cv::Point(box.x + 1, box.y + 1 + size.height), kFont, scale,
                  colour, 1, cv::LINE_AA);
      taken_.push_back(box);
      layout_.texts.push_back({text, box.x, box.y, box.width, box.height, scale});
      return true;
    }
    return false;
  }

  void DrawFarm(const v1::WaypointGraph& map) {
    std::map<std::string, std::vector<cv::Point>> rooms;
    for (const v1::Waypoint& w : map.waypoints()) {
      if (!w.room().empty()) rooms[w.room()].push_back(where_[w.id()]);
    }
    size_t colour = 0;
    std::vector<std::pair<std::string, cv::Point>> room_labels;
    for (const auto& [room, members] : rooms) {
      const cv::Scalar c = RoomColours()[colour++ % RoomColours().size()];
      cv::Point2d centre;
      for (const cv::Point& p : members) {
        cv::circle(image_, p, static_cast<int>(std::max(14.0 * unit_, kRoomRadiusM * scale_)), c,
                   cv::FILLED, cv::LINE_AA);
        centre += cv::Point2d(p);
      }
      centre *= 1.0 / static_cast<double>(members.size());
      room_labels.push_back({room, cv::Point(static_cast<int>(centre.x), static_cast<int>(centre.y))});
    }
    for (const v1::Edge& e : map.edges()) {
      const std::optional<cv::Point> a = Waypoint(e.from()), b = Waypoint(e.to());
      if (a && b) cv::line(image_, *a, *b, kEdge, std::max(1, static_cast<int>(2 * unit_)));
    }
    for (const auto& [id, p] : where_) cv::circle(image_, p, 3, kWaypoint, cv::FILLED, cv::LINE_AA);
    // Room names first: they say where the rest is.
    for (const auto& [room, at] : room_labels) Label(room, at, LabelScale(), cv::Scalar(90, 70, 50));
  }

  // The title across the top, smaller until it fits, cut if it still does not.
  void Title(std::string title) {
    double scale = TitleScale();
    const int room = image_.cols - 2 * Px(8);
    while (TextSize(title, scale).width > room && scale > kMinTextScale) scale *= 0.92;
    scale = std::max(scale, kMinTextScale);
    while (title.size() > 4 && TextSize(title, scale).width > room)
      title = title.substr(0, title.size() - 4) + "...";
    const cv::Size size = TextSize(title, scale);
    const cv::Point baseline(Px(8), (title_height_ + size.height) / 2);
    cv::putText(image_, title, baseline, kFont, scale, kText, 1, cv::LINE_AA);
    layout_.title = {title, baseline.x, baseline.y - size.height, size.width, size.height, scale};
  }

  // The legend's rows, in the order of the texts given to the constructor.
  void Legend(const std::vector<std::function<void(cv::Point)>>& swatches) {
    cv::rectangle(image_, legend_, cv::Scalar(255, 255, 255), cv::FILLED);
    cv::rectangle(image_, legend_, kEdge, 1);
    layout_.legend = {"", legend_.x, legend_.y, legend_.width, legend_.height, LegendScale()};
    for (size_t i = 0; i < legend_texts_.size() && i < swatches.size(); ++i) {
      const int column = static_cast<int>(i) % columns_, row = static_cast<int>(i) / columns_;
      const int x = legend_.x + column * column_width_ + Px(10);
      const int y = legend_.y + Px(5) + row * row_ + row_ / 2;
      swatches[i](cv::Point(x + swatch_ / 2 - Px(5), y));
      const cv::Size size = TextSize(legend_texts_[i], LegendScale());
      const cv::Point baseline(x + swatch_, y + size.height / 2);
      cv::putText(image_, legend_texts_[i], baseline, kFont, LegendScale(), kText, 1, cv::LINE_AA);
      layout_.texts.push_back({legend_texts_[i], baseline.x, baseline.y - size.height, size.width,
                               size.height, LegendScale()});
    }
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
  double TitleScale() const { return std::max(0.6 * unit_, 0.45); }
  double LegendScale() const { return std::max(0.45 * unit_, kMinTextScale); }
  static cv::Size TextSize(const std::string& text, double scale) {
    int baseline = 0;
    return cv::getTextSize(text, kFont, scale, 1, &baseline);
  }

  cv::Mat image_;
  double unit_;
  int margin_;
  std::vector<std::string> legend_texts_;
  int title_height_ = 0, row_ = 0, swatch_ = 0, columns_ = 1, column_width_ = 0;
  cv::Rect legend_, map_area_;
  double scale_ = 1, min_x_ = 0, min_y_ = 0;
  std::map<std::string, cv::Point> where_;
  std::vector<cv::Rect> taken_;
  PictureLayout layout_;
};

absl::Status CheckMap(const v1::WaypointGraph& map) {
  if (map.waypoints_size() == 0)
    return absl::FailedPreconditionError("the map has no waypoint: nothing to draw");
  return absl::OkStatus();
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
                                           PictureSize size, PictureLayout* layout) {
  if (absl::Status ok = CheckMap(map); !ok.ok()) return ok;
  // Objects by probability (the distribution's share of each object).
  std::map<std::string, double> probability;
  double top = 0;
  for (const v1::ScoredObject& s : episode.distribution()) {
    if (s.object_id().empty()) continue;
    probability[s.object_id()] += s.probability();
    top = std::max(top, probability[s.object_id()]);
  }
  const auto percent = [](double p) {
    return p >= 0.095 ? absl::StrFormat("%.0f%%", 100 * p) : absl::StrFormat("%.1f%%", 100 * p);
  };
  // The colours' meaning in the belief's own figures: the likeliest object's probability, a
  // quarter of it (half way on the colour scale), and nothing.
  const std::vector<std::string> legend = {
      "waypoint",
      "edge",
      "room",
      top > 0 ? absl::StrCat("object, p ", percent(top)) : "object, likeliest",
      top > 0 ? absl::StrCat("object, p ", percent(top / 4)) : "object, less likely",
      "object, p ~ 0",
      "planned route",
      "path walked",
      "start",
      "target found"};
  Canvas canvas(map, size, legend);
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

  // The likeliest drawn last (on top) and labelled first (a crowded corner keeps their names).
  std::vector<const v1::SeenObject*> by_probability;
  for (const v1::SeenObject& o : objects) by_probability.push_back(&o);
  const auto p_of = [&](const v1::SeenObject* o) {
    auto it = probability.find(o->id());
    return it == probability.end() ? 0.0 : it->second;
  };
  std::stable_sort(by_probability.begin(), by_probability.end(),
                   [&](const v1::SeenObject* a, const v1::SeenObject* b) { return p_of(a) < p_of(b); });
  for (const v1::SeenObject* o : by_probability) canvas.Object(*o, Heat(top > 0 ? p_of(o) / top : 0));
  if (std::optional<cv::Point> start = canvas.Waypoint(episode.start_waypoint_id()))
    cv::drawMarker(image, *start, kStart, cv::MARKER_TRIANGLE_UP, canvas.Px(18), canvas.Px(3));
  if (episode.found()) {
    const cv::Point found = canvas.At(episode.found_position().x(), episode.found_position().y());
    cv::drawMarker(image, found, kFound, cv::MARKER_STAR, canvas.Px(22), canvas.Px(3));
    canvas.Label(episode.request().target_label(), found, canvas.LabelScale() * 1.2);
  }
  for (auto it = by_probability.rbegin(); it != by_probability.rend(); ++it) {
    const double p = p_of(*it);
    if (p < 0.01) break;  // what the belief gives nothing is not named
    canvas.Label(absl::StrCat((*it)->label(), " ", percent(p)),
                 canvas.At((*it)->position().x(), (*it)->position().y()), canvas.LabelScale());
  }

  const std::string state = v1::EpisodeState_Name(episode.state()).substr(14);
  canvas.Title(absl::StrFormat("%s%sfind the %s (%s%s) - %s, %.1f m, %d stops", farm_name,
                               farm_name.empty() ? "" : ": ", episode.request().target_label(),
                               episode.request().method(),
                               episode.request().replan() ? "+replan" : "", state,
                               episode.distance_walked(), episode.stops_size()));
  const int u = canvas.Px(1);
  canvas.Legend({
      [&](cv::Point p) { cv::circle(image, p, 4 * u, kWaypoint, cv::FILLED); },
      [&](cv::Point p) {
        cv::line(image, p - cv::Point(10 * u, 0), p + cv::Point(10 * u, 0), kEdge, 2 * u);
      },
      [&](cv::Point p) { cv::circle(image, p, 9 * u, RoomColours()[0], cv::FILLED); },
      [&](cv::Point p) { Square(image, p, 4 * u, Heat(1)); },
      [&](cv::Point p) { Square(image, p, 4 * u, Heat(0.25)); },
      [&](cv::Point p) { Square(image, p, 4 * u, Heat(0)); },
      [&](cv::Point p) {
        cv::line(image, p - cv::Point(10 * u, 0), p + cv::Point(10 * u, 0), kPlanned, 1);
      },
      [&](cv::Point p) {
        cv::line(image, p - cv::Point(10 * u, 0), p + cv::Point(10 * u, 0), kWalked, 3 * u);
      },
      [&](cv::Point p) { cv::drawMarker(image, p, kStart, cv::MARKER_TRIANGLE_UP, 14 * u, 2 * u); },
      [&](cv::Point p) { cv::drawMarker(image, p, kFound, cv::MARKER_STAR, 16 * u, 2 * u); },
  });
  if (layout != nullptr) *layout = canvas.layout();
  return canvas.Png();
}

absl::StatusOr<std::string> DrawFarmPng(const v1::WaypointGraph& map, const std::string& farm_name,
                                        const std::vector<v1::SeenObject>& objects,
                                        PictureSize size, PictureLayout* layout) {
  if (absl::Status ok = CheckMap(map); !ok.ok()) return ok;
  Canvas canvas(map, size, {"waypoint", "room", "object (colour by label)"});
  cv::Mat& image = canvas.image();
  canvas.DrawFarm(map);
  std::map<std::string, int> count;
  for (const v1::SeenObject& o : objects) {
    canvas.Object(o, LabelColour(o.label()));
    ++count[o.label()];
  }
  for (const v1::SeenObject& o : objects) {
    canvas.Label(o.label(), canvas.At(o.position().x(), o.position().y()), canvas.LabelScale(),
                 LabelColour(o.label()));
  }
  canvas.Title(absl::StrFormat("%s%sremembered objects: %d of %d kinds", farm_name,
                               farm_name.empty() ? "" : ": ", static_cast<int>(objects.size()),
                               static_cast<int>(count.size())));
  const int u = canvas.Px(1);
  canvas.Legend({
      [&](cv::Point p) { cv::circle(image, p, 4 * u, kWaypoint, cv::FILLED); },
      [&](cv::Point p) { cv::circle(image, p, 9 * u, RoomColours()[0], cv::FILLED); },
      [&](cv::Point p) { Square(image, p, 4 * u, LabelColour("object")); },
  });
  if (layout != nullptr) *layout = canvas.layout();
  return canvas.Png();
}

}  // namespace losae::mapviz
