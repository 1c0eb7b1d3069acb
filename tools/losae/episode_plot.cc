#include "tools/losae/episode_plot.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "opencv2/imgcodecs.hpp"
#include "opencv2/imgproc.hpp"

namespace losae::cli {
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

}  // namespace

absl::Status PlotEpisode(const v1::Episode& episode, const v1::ListObjectsResponse& objects,
                         const world::World* world, const std::string& png_path) {
  if (world == nullptr)
    return absl::InvalidArgumentError("--plot needs --world (the farm's geometry and rooms)");
  absl::StatusOr<world::WaypointGraph> graph = world::BuildGraph(*world);
  if (!graph.ok()) return graph.status();
  double min_x = 1e18, min_y = 1e18, max_x = -1e18, max_y = -1e18;
  for (const world::Waypoint& w : world->waypoints) {
    min_x = std::min(min_x, w.x), max_x = std::max(max_x, w.x);
    min_y = std::min(min_y, w.y), max_y = std::max(max_y, w.y);
  }
  const int width = 1100, legend = 260, margin = 50;
  const double scale = std::min((width - legend - 2 * margin) / std::max(1.0, max_x - min_x),
                                (800.0 - 2 * margin) / std::max(1.0, max_y - min_y));
  const int height = static_cast<int>((max_y - min_y) * scale) + 2 * margin + 40;
  cv::Mat image(std::max(height, 420), width, CV_8UC3, cv::Scalar(250, 250, 250));
  auto at = [&](double x, double y) {
    return cv::Point(margin + static_cast<int>((x - min_x) * scale),
                     image.rows - margin - static_cast<int>((y - min_y) * scale));
  };
  std::map<std::string, cv::Point> where;
  for (const world::Waypoint& w : world->waypoints) where[w.id] = at(w.x, w.y);

  // Rooms: a soft disc under each member waypoint and the name at their centre.
  const auto rooms = world::RoomMembership(*world);
  size_t colour = 0;
  for (const auto& [room, members] : rooms) {
    const cv::Scalar c = RoomColours()[colour++ % RoomColours().size()];
    cv::Point2d centre;
    for (const std::string& id : members) {
      cv::circle(image, where[id], static_cast<int>(std::max(14.0, 2.2 * scale)), c, cv::FILLED,
                 cv::LINE_AA);
      centre += cv::Point2d(where[id]);
    }
    centre *= 1.0 / std::max<size_t>(1, members.size());
    cv::putText(image, room,
                cv::Point(static_cast<int>(centre.x) - 30, static_cast<int>(centre.y) - 18),
                cv::FONT_HERSHEY_SIMPLEX, 0.4, kText, 1, cv::LINE_AA);
  }
  for (const world::Edge& e : world->edges)
    cv::line(image, where[e.from], where[e.to], kEdge, 2, cv::LINE_AA);
  for (const world::Waypoint& w : world->waypoints) {
    cv::circle(image, where[w.id], 3, kWaypoint, cv::FILLED, cv::LINE_AA);
  }

  // The first plan's route, stop to stop.
  if (episode.plans_size() > 0) {
    std::vector<cv::Point> route = {where[episode.start_waypoint_id()]};
    for (const v1::PlannedStop& stop : episode.plans(0).stops()) {
      for (const std::string& id : stop.route()) route.push_back(where[id]);
      route.push_back(where[stop.waypoint_id()]);
    }
    cv::polylines(image, route, false, kPlanned, 1, cv::LINE_AA);
  }
  // The walk: geodesic routes between the stops in the order visited, then up to the target.
  std::vector<cv::Point> walked;
  std::string from = episode.start_waypoint_id();
  auto walk_to = [&](const std::string& to) {
    const std::optional<int> a = graph->IndexOf(from), b = graph->IndexOf(to);
    if (!a || !b) return;
    for (int node : graph->From(*a).RouteTo(*b)) walked.push_back(where[graph->id(node)]);
    from = to;
  };
  walked.push_back(where[from]);
  for (const v1::StopResult& s : episode.stops()) {
    if (!s.skipped()) walk_to(s.waypoint_id());
  }
  if (episode.found())
    walked.push_back(at(episode.found_position().x(), episode.found_position().y()));
  cv::polylines(image, walked, false, kWalked, 3, cv::LINE_AA);

  // Objects by probability (the distribution's share of each object).
  std::map<std::string, double> probability;
  double top = 1e-12;
  for (const v1::ScoredObject& s : episode.distribution()) {
    probability[s.object_id()] += s.probability();
    top = std::max(top, s.probability());
  }
  for (const v1::SeenObject& o : objects.objects()) {
    const cv::Point p = at(o.position().x(), o.position().y());
    const double share = probability.count(o.id()) ? probability[o.id()] / top : 0;
    cv::rectangle(image, p - cv::Point(4, 4), p + cv::Point(4, 4), Heat(share), cv::FILLED);
    if (share > 0.5)
      cv::putText(image, o.label(), p + cv::Point(6, 4), cv::FONT_HERSHEY_SIMPLEX, 0.35, kText, 1,
                  cv::LINE_AA);
  }
  const cv::Point start = where[episode.start_waypoint_id()];
  cv::drawMarker(image, start, kStart, cv::MARKER_TRIANGLE_UP, 18, 3);
  if (episode.found()) {
    const cv::Point found = at(episode.found_position().x(), episode.found_position().y());
    cv::drawMarker(image, found, kFound, cv::MARKER_STAR, 22, 3);
    cv::putText(image, episode.request().target_label(), found + cv::Point(10, -10),
                cv::FONT_HERSHEY_SIMPLEX, 0.5, kText, 1, cv::LINE_AA);
  }

  // Title and legend.
  const std::string state = v1::EpisodeState_Name(episode.state()).substr(14);
  cv::putText(image,
              absl::StrFormat("%s: find the %s (%s%s) - %s, %.1f m, %d stops", world->name,
                              episode.request().target_label(), episode.request().method(),
                              episode.request().replan() ? "+replan" : "", state,
                              episode.distance_walked(), episode.stops_size()),
              cv::Point(margin, 28), cv::FONT_HERSHEY_SIMPLEX, 0.6, kText, 1, cv::LINE_AA);
  const int lx = width - legend + 10;
  int ly = 70;
  auto entry = [&](const std::function<void(cv::Point)>& swatch, const std::string& text) {
    swatch(cv::Point(lx + 10, ly));
    cv::putText(image, text, cv::Point(lx + 30, ly + 5), cv::FONT_HERSHEY_SIMPLEX, 0.45, kText, 1,
                cv::LINE_AA);
    ly += 26;
  };
  cv::rectangle(image, cv::Point(lx - 5, 45), cv::Point(width - 10, 45 + 26 * 9),
                cv::Scalar(255, 255, 255), cv::FILLED);
  cv::rectangle(image, cv::Point(lx - 5, 45), cv::Point(width - 10, 45 + 26 * 9), kEdge, 1);
  entry([&](cv::Point p) { cv::circle(image, p, 4, kWaypoint, cv::FILLED); }, "waypoint");
  entry([&](cv::Point p) { cv::line(image, p - cv::Point(10, 0), p + cv::Point(10, 0), kEdge, 2); },
        "edge");
  entry([&](cv::Point p) { cv::circle(image, p, 9, RoomColours()[0], cv::FILLED); }, "room");
  entry(
      [&](cv::Point p) {
        cv::rectangle(image, p - cv::Point(4, 4), p + cv::Point(4, 4), Heat(1), cv::FILLED);
      },
      "object, likely");
  entry(
      [&](cv::Point p) {
        cv::rectangle(image, p - cv::Point(4, 4), p + cv::Point(4, 4), Heat(0), cv::FILLED);
      },
      "object, unlikely");
  entry(
      [&](cv::Point p) {
        cv::line(image, p - cv::Point(10, 0), p + cv::Point(10, 0), kPlanned, 1);
      },
      "planned route");
  entry(
      [&](cv::Point p) { cv::line(image, p - cv::Point(10, 0), p + cv::Point(10, 0), kWalked, 3); },
      "path walked");
  entry([&](cv::Point p) { cv::drawMarker(image, p, kStart, cv::MARKER_TRIANGLE_UP, 14, 2); },
        "start");
  entry([&](cv::Point p) { cv::drawMarker(image, p, kFound, cv::MARKER_STAR, 16, 2); },
        "target found");
  if (!cv::imwrite(png_path, image))
    return absl::UnavailableError(absl::StrCat("cannot write ", png_path));
  return absl::OkStatus();
}

}  // namespace losae::cli
