// A small SVG writer for the CLI's plots (success curves, reliability diagrams): panels with
// axes, polylines, interval bars, points and labels. Text out, nothing written.
#pragma once

#include <cstdio>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace strata::cli::svg {

inline std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

inline const char* colour(int i) {
  static const char* c[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b"};
  return c[i % 6];
}

/// A plot area at (x0, y0) of pw x ph pixels mapping [xmin, xmax] x [ymin, ymax].
struct Panel {
  double x0, y0, pw, ph, xmin, xmax, ymin = 0, ymax = 1;
  double X(double x) const { return x0 + (xmax > xmin ? (x - xmin) / (xmax - xmin) : 0.5) * pw; }
  double Y(double y) const { return y0 + ph - (y - ymin) / (ymax - ymin) * ph; }
};

class Doc {
 public:
  Doc(int w, int h) : w_(w), h_(h) {}
  void text(double x, double y, const std::string& s, const char* anchor = "middle", int size = 12,
            const char* fill = "black", const std::string& extra = "") {
    o_ << "<text x=\"" << num(x) << "\" y=\"" << num(y) << "\" text-anchor=\"" << anchor << "\" font-size=\"" << size
       << "\" fill=\"" << fill << "\"" << extra << ">" << s << "</text>\n";
  }
  void line(double x1, double y1, double x2, double y2, const char* stroke, const std::string& extra = "") {
    o_ << "<line x1=\"" << num(x1) << "\" y1=\"" << num(y1) << "\" x2=\"" << num(x2) << "\" y2=\"" << num(y2)
       << "\" stroke=\"" << stroke << "\"" << extra << "/>\n";
  }
  void circle(double x, double y, double r, const char* fill) {
    o_ << "<circle cx=\"" << num(x) << "\" cy=\"" << num(y) << "\" r=\"" << num(r) << "\" fill=\"" << fill << "\"/>\n";
  }
  void polyline(const std::vector<std::pair<double, double>>& pts, const char* stroke) {
    o_ << "<polyline fill=\"none\" stroke-width=\"2\" stroke=\"" << stroke << "\" points=\"";
    for (auto [x, y] : pts) o_ << num(x) << "," << num(y) << " ";
    o_ << "\"/>\n";
  }
  /// The panel's frame, y ticks (as percentages when `percent`), x ticks at `xticks`, labels.
  void axes(const Panel& p, const std::vector<double>& xticks, const std::string& xlabel, const std::string& ylabel,
            bool percent) {
    o_ << "<rect x=\"" << num(p.x0) << "\" y=\"" << num(p.y0) << "\" width=\"" << num(p.pw) << "\" height=\""
       << num(p.ph) << "\" fill=\"none\" stroke=\"black\"/>\n";
    for (int t = 0; t <= 4; ++t) {
      double v = p.ymin + (p.ymax - p.ymin) * t / 4.0;
      line(p.x0 - 4, p.Y(v), p.x0, p.Y(v), "black");
      text(p.x0 - 7, p.Y(v) + 4, percent ? std::to_string(int(v * 100 + 0.5)) + "%" : num(v), "end", 11);
    }
    for (double x : xticks) {
      line(p.X(x), p.y0 + p.ph, p.X(x), p.y0 + p.ph + 4, "black");
      text(p.X(x), p.y0 + p.ph + 16, num(x), "middle", 11);
    }
    if (!xlabel.empty()) text(p.x0 + p.pw / 2, p.y0 + p.ph + 32, xlabel);
    if (!ylabel.empty()) {
      double cy = p.y0 + p.ph / 2, cx = p.x0 - 42;
      text(cx, cy, ylabel, "middle", 12, "black",
           " transform=\"rotate(-90 " + num(cx) + " " + num(cy) + ")\"");
    }
  }
  std::string str() const {
    std::ostringstream s;
    s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << w_ << "\" height=\"" << h_
      << "\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
      << o_.str() << "</svg>\n";
    return s.str();
  }

 private:
  int w_, h_;
  std::ostringstream o_;
};

}  // namespace strata::cli::svg
