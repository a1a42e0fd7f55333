// The perception layer's one PNG chart writer (internal): a white BGR canvas, a plot area that
// maps [0, xmax] x [0, 1] to pixels, its frame, series of points joined by lines, and labels.
// reliability_diagram() and recall_chart() draw with it. (SVG plots: strata/domain/plot.hpp.)
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <opencv2/imgproc.hpp>

namespace strata::perception {

class PngChart {
 public:
  /// A `width` x `height` canvas; the plot area starts `left` pixels from the left edge, ends
  /// `bottom` pixels above the bottom edge, and is `pw` x `ph` pixels.
  PngChart(int width, int height, int left, int bottom, int pw, int ph, double xmax)
      : img(height, width, CV_8UC3, cv::Scalar(255, 255, 255)), left_(left), base_(height - bottom), pw_(pw),
        ph_(ph), xmax_(xmax) {}
  /// The pixel of data point (x, y).
  cv::Point pt(double x, double y) const { return cv::Point(left_ + int(x / xmax_ * pw_), base_ - int(y * ph_)); }
  /// A black frame from (0, 0) to (x, 1): the plot area's when x is xmax.
  void frame(double x) { cv::rectangle(img, pt(0, 0), pt(x, 1), cv::Scalar(0, 0, 0), 1); }
  /// Points (filled discs of `radius`) joined by lines, in order.
  void series(const std::vector<std::pair<double, double>>& xy, int radius, const cv::Scalar& colour) {
    for (size_t i = 0; i < xy.size(); ++i) {
      cv::circle(img, pt(xy[i].first, xy[i].second), radius, colour, cv::FILLED, cv::LINE_AA);
      if (i) cv::line(img, pt(xy[i - 1].first, xy[i - 1].second), pt(xy[i].first, xy[i].second), colour, 1, cv::LINE_AA);
    }
  }
  /// A label with its baseline starting at `at` (Hershey simplex, antialiased).
  void text(const std::string& s, cv::Point at, double scale, const cv::Scalar& colour = cv::Scalar(0, 0, 0)) {
    cv::putText(img, s, at, cv::FONT_HERSHEY_SIMPLEX, scale, colour, 1, cv::LINE_AA);
  }

  cv::Mat img;

 private:
  int left_, base_, pw_, ph_;
  double xmax_;
};

}  // namespace strata::perception
