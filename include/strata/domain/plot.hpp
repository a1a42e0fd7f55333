// strata/domain/plot.hpp — the one SVG writer of strata's plots (the paper experiment's
// results.svg, the robustness experiment's success curves and reliability diagrams): a document
// of elements, panels mapping data to pixels, axes, polylines, interval bars, points and labels.
// Text out: nothing is written to a file or a stream.
//
// Example:
//   plot::Doc d(640, 420);
//   plot::Panel pan{70, 40, 420, 300, /*xmin=*/0, /*xmax=*/3};
//   d.axes(pan, {0, 1, 2, 3}, "level", "goal satisfaction", /*percent=*/true);
//   d.polyline({{pan.X(0), pan.Y(0.9)}, {pan.X(3), pan.Y(0.4)}}, plot::colour(0));
//   std::string svg = d.str();
//
// Numbers in attributes are written by the document's formatter (num: "%.4g" by default).
// PNG figures are drawn by the perception layer with OpenCV (perception/chart.hpp, behind
// perception::reliability_diagram and perception::recall_chart).
#pragma once

#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace strata::domain::plot {

/// "%.4g": 4 significant digits (the default formatter).
std::string num(double v);
/// "%.4f" without trailing zeros or a trailing point: 0.5, 12, 0.1235.
std::string fixed(double v);
/// The i-th colour of the default palette (six, cycled).
const char* colour(int i);

/// A plot area at (x0, y0) of pw x ph pixels mapping [xmin, xmax] x [ymin, ymax].
struct Panel {
  double x0, y0, pw, ph, xmin, xmax, ymin = 0, ymax = 1;
  double X(double x) const { return x0 + (xmax > xmin ? (x - xmin) / (xmax - xmin) : 0.5) * pw; }
  double Y(double y) const { return y0 + ph - (y - ymin) / (ymax - ymin) * ph; }
};

/// Attributes of an element, written in this order: name="value".
using Attrs = std::vector<std::pair<std::string, std::string>>;

class Doc {
 public:
  using Format = std::string (*)(double);
  Doc(int width, int height, Format format = num) : w_(width), h_(height), fmt_(format) {}
  /// A number as this document writes it.
  std::string n(double v) const { return fmt_(v); }
  /// <tag a="v" ...>content</tag>, or <tag a="v" .../> without content; a newline after it
  /// unless `end_line` is false.
  void element(const std::string& tag, const Attrs& attrs, const std::optional<std::string>& content = std::nullopt,
               bool end_line = true);
  /// A label at (x, y); `fill` nullptr or `size` 0 leave those attributes out.
  void text(double x, double y, const std::string& s, const char* anchor = "middle", int size = 12,
            const char* fill = "black", const Attrs& extra = {});
  void line(double x1, double y1, double x2, double y2, const char* stroke, const Attrs& extra = {});
  void circle(double x, double y, double r, const char* fill);
  /// An unfilled rectangle with a black stroke (a panel's frame).
  void frame(double x, double y, double w, double h);
  void polyline(const std::vector<std::pair<double, double>>& pts, const char* stroke);
  /// The panel's frame, y ticks (as percentages when `percent`), x ticks at `xticks`, labels.
  void axes(const Panel& p, const std::vector<double>& xticks, const std::string& xlabel, const std::string& ylabel,
            bool percent);
  /// The whole document: the <svg> element (white background, sans-serif 12) around the elements.
  std::string str() const;

 private:
  int w_, h_;
  Format fmt_;
  std::ostringstream o_;
};

}  // namespace strata::domain::plot
