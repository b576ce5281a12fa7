#include "tenax/report/plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

namespace tenax {
namespace {

std::string Format(double v) {
  char buf[32];
  if (std::abs(v) >= 100 || v == std::floor(v)) std::snprintf(buf, sizeof(buf), "%.0f", v);
  else std::snprintf(buf, sizeof(buf), "%.2g", v);
  return buf;
}

// A "nice" tick step (1, 2 or 5 times a power of ten) for a range.
double TickStep(double range) {
  const double raw = range / 5.0;
  const double p = std::pow(10.0, std::floor(std::log10(std::max(raw, 1e-12))));
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (raw <= m * p) return m * p;
  }
  return 10 * p;
}

}  // namespace

cv::Mat PlotSeries(const std::vector<Series>& series, const std::string& title, const std::string& x_label,
                   const std::string& y_label, double y_min, double y_max, cv::Size size,
                   const std::vector<Marker>& markers) {
  cv::Mat img(size, CV_8UC3, cv::Scalar(255, 255, 255));
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (const auto& s : series) {
    for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      x0 = std::min(x0, s.x[i]);
      x1 = std::max(x1, s.x[i]);
      y0 = std::min(y0, s.y[i]);
      y1 = std::max(y1, s.y[i]);
    }
  }
  for (const auto& m : markers) x0 = std::min(x0, m.x), x1 = std::max(x1, m.x);
  if (x0 > x1) x0 = 0, x1 = 1;
  if (y_min < y_max) y0 = y_min, y1 = y_max;
  if (y0 > y1) y0 = 0, y1 = 1;
  if (x1 - x0 < 1e-12) x1 = x0 + 1;
  if (y1 - y0 < 1e-12) y1 = y0 + 1;
  const int left = 70, right = 20, top = 36, bottom = 48;
  const cv::Rect area(left, top, size.width - left - right, size.height - top - bottom);
  auto px = [&](double x, double y) {
    return cv::Point(area.x + static_cast<int>((x - x0) / (x1 - x0) * area.width),
                     area.y + area.height - static_cast<int>((y - y0) / (y1 - y0) * area.height));
  };
  const cv::Scalar grid(225, 225, 225), ink(60, 60, 60);
  const double xs = TickStep(x1 - x0), ys = TickStep(y1 - y0);
  for (double x = std::ceil(x0 / xs) * xs; x <= x1 + 1e-9; x += xs) {
    cv::line(img, px(x, y0), px(x, y1), grid, 1);
    cv::putText(img, Format(x), px(x, y0) + cv::Point(-10, 18), cv::FONT_HERSHEY_SIMPLEX, 0.4, ink, 1, cv::LINE_AA);
  }
  for (double y = std::ceil(y0 / ys) * ys; y <= y1 + 1e-9; y += ys) {
    cv::line(img, px(x0, y), px(x1, y), grid, 1);
    cv::putText(img, Format(y), px(x0, y) + cv::Point(-45, 4), cv::FONT_HERSHEY_SIMPLEX, 0.4, ink, 1, cv::LINE_AA);
  }
  cv::rectangle(img, area, ink, 1);
  for (const auto& m : markers) {
    const double y_from = y1 - std::clamp(m.height, 0.0, 1.0) * (y1 - y0);
    cv::line(img, px(m.x, y_from), px(m.x, y1), m.colour, 1, cv::LINE_AA);
  }
  for (const auto& s : series) {
    for (size_t i = 1; i < s.x.size() && i < s.y.size(); ++i) {
      if (s.max_gap > 0 && s.x[i] - s.x[i - 1] > s.max_gap) continue;
      cv::line(img, px(s.x[i - 1], s.y[i - 1]), px(s.x[i], s.y[i]), s.colour, 2, cv::LINE_AA);
    }
  }
  cv::putText(img, title, cv::Point(left, 22), cv::FONT_HERSHEY_SIMPLEX, 0.55, ink, 1, cv::LINE_AA);
  cv::putText(img, x_label, cv::Point(area.x + area.width / 2 - 20, size.height - 10), cv::FONT_HERSHEY_SIMPLEX, 0.45,
              ink, 1, cv::LINE_AA);
  cv::putText(img, y_label, cv::Point(6, top - 8), cv::FONT_HERSHEY_SIMPLEX, 0.45, ink, 1, cv::LINE_AA);
  // The legend, in the plot's top-right corner on a light box as wide as its longest label.
  struct Entry {
    std::string label;
    cv::Scalar colour;
    int thickness;
  };
  std::vector<Entry> legend;
  for (const auto& s : series) {
    if (!s.label.empty()) legend.push_back({s.label, s.colour, 2});
  }
  for (const auto& m : markers) {
    if (m.label.empty()) continue;
    const bool shown = std::any_of(legend.begin(), legend.end(), [&](const Entry& e) { return e.label == m.label; });
    if (!shown) legend.push_back({m.label, m.colour, 1});
  }
  if (legend.empty()) return img;
  int text_width = 0;
  for (const Entry& e : legend) {
    int baseline = 0;
    text_width = std::max(text_width, cv::getTextSize(e.label, cv::FONT_HERSHEY_SIMPLEX, 0.42, 1, &baseline).width);
  }
  const int box_x = std::max(area.x, area.x + area.width - text_width - 44);
  const cv::Rect box(box_x, top + 2, area.x + area.width - box_x - 2, 18 * static_cast<int>(legend.size()) + 4);
  // Translucent, so that what the data draws under it still shows.
  cv::Mat under = img(box & cv::Rect(0, 0, img.cols, img.rows));
  cv::addWeighted(under, 0.35, cv::Mat(under.size(), under.type(), cv::Scalar(255, 255, 255)), 0.65, 0.0, under);
  int ly = top + 16;
  for (const Entry& e : legend) {
    cv::line(img, cv::Point(box_x + 6, ly - 4), cv::Point(box_x + 31, ly - 4), e.colour, e.thickness);
    cv::putText(img, e.label, cv::Point(box_x + 38, ly), cv::FONT_HERSHEY_SIMPLEX, 0.42, ink, 1, cv::LINE_AA);
    ly += 18;
  }
  return img;
}

}  // namespace tenax
