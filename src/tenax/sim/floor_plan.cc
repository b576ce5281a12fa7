#include "tenax/sim/floor_plan.h"

#include <cmath>

#include <opencv2/imgproc.hpp>

namespace tenax {

cv::Mat DrawFloorPlan(const WorldInfo& world, const std::vector<Eigen::Vector2d>& path,
                      const std::vector<PlanMarker>& markers, double s, const std::vector<PlanCells>& layers) {
  const double margin = 0.3;
  const double x0 = world.floor_min_x - margin, x1 = world.floor_max_x + margin;
  const double y0 = world.floor_min_y - margin, y1 = world.floor_max_y + margin;
  const int w = static_cast<int>(std::ceil((x1 - x0) * s)), h = static_cast<int>(std::ceil((y1 - y0) * s));
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(235, 235, 235));
  // World x right, y up in the picture.
  auto px = [&](double x, double y) { return cv::Point2d((x - x0) * s, (y1 - y) * s); };
  auto fill_box = [&](const Footprint& o, const cv::Scalar& colour) {
    const double c = std::cos(o.yaw), sn = std::sin(o.yaw);
    std::vector<cv::Point> corners;
    for (auto [a, b] : {std::pair{1, 1}, {-1, 1}, {-1, -1}, {1, -1}}) {
      const double lx = a * o.half_x, ly = b * o.half_y;
      corners.push_back(px(o.x + c * lx - sn * ly, o.y + sn * lx + c * ly));
    }
    cv::fillConvexPoly(img, corners, colour, cv::LINE_AA);
  };
  if (world.floors.empty()) {
    cv::rectangle(img, px(world.floor_min_x, world.floor_max_y), px(world.floor_max_x, world.floor_min_y),
                  cv::Scalar(255, 255, 255), cv::FILLED);
  }
  for (const auto& f : world.floors) fill_box(f, cv::Scalar(255, 255, 255));
  for (const auto& layer : layers) {
    const double h2 = layer.size / 2;
    for (const auto& c : layer.centres) {
      cv::rectangle(img, px(c.x() - h2, c.y() + h2), px(c.x() + h2, c.y() - h2), layer.colour, cv::FILLED);
    }
  }
  // A 1 m grid for scale.
  for (double gx = std::ceil(x0); gx <= x1; gx += 1.0) cv::line(img, px(gx, y0), px(gx, y1), cv::Scalar(215, 215, 215), 1);
  for (double gy = std::ceil(y0); gy <= y1; gy += 1.0) cv::line(img, px(x0, gy), px(x1, gy), cv::Scalar(215, 215, 215), 1);
  for (const auto& o : world.obstacles) {
    const cv::Scalar fill(90, 90, 90);
    if (o.shape == Footprint::Shape::kCircle) {
      cv::circle(img, px(o.x, o.y), static_cast<int>(o.radius * s), fill, cv::FILLED, cv::LINE_AA);
    } else {
      fill_box(o, fill);
    }
  }
  for (size_t i = 1; i < path.size(); ++i) {
    if ((path[i] - path[i - 1]).norm() > 0.5) continue;  // a kidnap: no line across the room
    cv::line(img, px(path[i - 1].x(), path[i - 1].y()), px(path[i].x(), path[i].y()), cv::Scalar(200, 90, 20), 2,
             cv::LINE_AA);
  }
  if (!path.empty()) cv::circle(img, px(path.front().x(), path.front().y()), 6, cv::Scalar(40, 170, 40), cv::FILLED);
  for (const auto& m : markers) {
    const cv::Point2d p = px(m.x, m.y);
    switch (m.kind) {
      case PlanMarker::Kind::kCollision:
        cv::drawMarker(img, p, cv::Scalar(30, 30, 220), cv::MARKER_TILTED_CROSS, 14, 3);
        break;
      case PlanMarker::Kind::kFault:
        cv::drawMarker(img, p, cv::Scalar(30, 60, 120), cv::MARKER_DIAMOND, 12, 2);
        break;
      case PlanMarker::Kind::kRecovery:
        cv::circle(img, p, 6, cv::Scalar(200, 180, 0), 2, cv::LINE_AA);
        break;
      case PlanMarker::Kind::kKidnap:
        cv::drawMarker(img, p, cv::Scalar(200, 0, 200), cv::MARKER_STAR, 14, 2);
        break;
    }
  }
  cv::putText(img, "1 m grid; blue: path; red x: collision; brown: fault; magenta: kidnap; cyan: recovery",
              cv::Point(6, h - 8), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
  std::string labels;
  for (const auto& layer : layers) {
    if (!layer.label.empty()) labels += (labels.empty() ? "" : "; ") + layer.label;
  }
  if (!labels.empty()) {
    cv::copyMakeBorder(img, img, 0, 18, 0, 0, cv::BORDER_CONSTANT, cv::Scalar(235, 235, 235));
    cv::putText(img, labels, cv::Point(6, h + 10), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(60, 60, 60), 1,
                cv::LINE_AA);
  }
  return img;
}

}  // namespace tenax
