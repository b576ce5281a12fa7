#pragma once
// Minimal line plots as PNG-ready images (OpenCV drawing), for metrics over time.

#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace tenax {

struct Series {
  std::string label;
  std::vector<double> x, y;
  cv::Scalar colour{200, 90, 20};
  double max_gap = 0.0;  // > 0: consecutive points further apart in x are not joined
};

// A vertical line across the plot at x (an event), in the legend once per label.
struct Marker {
  double x = 0.0;
  cv::Scalar colour{0, 0, 200};
  std::string label;
  // The share of the plot's height the line spans from the top: 1, across it; less, a tick along
  // the top edge (for events so many — hundreds of loop closures — that full lines would hide the
  // curves).
  double height = 1.0;
};

// A plot of the series on shared axes with ticks, labels and a legend. y_min/y_max fix the y range
// when y_min < y_max; otherwise it is fitted to the data.
cv::Mat PlotSeries(const std::vector<Series>& series, const std::string& title, const std::string& x_label,
                   const std::string& y_label, double y_min = 0.0, double y_max = 0.0, cv::Size size = {720, 360},
                   const std::vector<Marker>& markers = {});

}  // namespace tenax
