// The SVG writer of strata's plots (see strata/domain/plot.hpp).
#include "strata/domain/plot.hpp"

#include <cstdio>

namespace strata::domain::plot {

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

std::string fixed(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4f", x);
  std::string s = buf;
  while (s.size() > 1 && s.back() == '0') s.pop_back();
  if (s.back() == '.') s.pop_back();
  return s;
}

const char* colour(int i) {
  static const char* c[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b"};
  return c[i % 6];
}

void Doc::element(const std::string& tag, const Attrs& attrs, const std::optional<std::string>& content,
                  bool end_line) {
  o_ << "<" << tag;
  for (const auto& [k, v] : attrs) o_ << " " << k << "=\"" << v << "\"";
  if (!content)
    o_ << "/>";
  else
    o_ << ">" << *content << "</" << tag << ">";
  if (end_line) o_ << "\n";
}

void Doc::text(double x, double y, const std::string& s, const char* anchor, int size, const char* fill,
               const Attrs& extra) {
  Attrs a = {{"x", n(x)}, {"y", n(y)}, {"text-anchor", anchor}};
  if (size) a.emplace_back("font-size", std::to_string(size));
  if (fill) a.emplace_back("fill", fill);
  a.insert(a.end(), extra.begin(), extra.end());
  element("text", a, s);
}

void Doc::line(double x1, double y1, double x2, double y2, const char* stroke, const Attrs& extra) {
  Attrs a = {{"x1", n(x1)}, {"y1", n(y1)}, {"x2", n(x2)}, {"y2", n(y2)}, {"stroke", stroke}};
  a.insert(a.end(), extra.begin(), extra.end());
  element("line", a);
}

void Doc::circle(double x, double y, double r, const char* fill) {
  element("circle", {{"cx", n(x)}, {"cy", n(y)}, {"r", n(r)}, {"fill", fill}});
}

void Doc::frame(double x, double y, double w, double h) {
  element("rect", {{"x", n(x)}, {"y", n(y)}, {"width", n(w)}, {"height", n(h)}, {"fill", "none"}, {"stroke", "black"}});
}

void Doc::polyline(const std::vector<std::pair<double, double>>& pts, const char* stroke) {
  std::string points;
  for (auto [x, y] : pts) points += n(x) + "," + n(y) + " ";
  element("polyline", {{"fill", "none"}, {"stroke-width", "2"}, {"stroke", stroke}, {"points", points}});
}

void Doc::axes(const Panel& p, const std::vector<double>& xticks, const std::string& xlabel, const std::string& ylabel,
               bool percent) {
  frame(p.x0, p.y0, p.pw, p.ph);
  for (int t = 0; t <= 4; ++t) {
    double v = p.ymin + (p.ymax - p.ymin) * t / 4.0;
    line(p.x0 - 4, p.Y(v), p.x0, p.Y(v), "black");
    text(p.x0 - 7, p.Y(v) + 4, percent ? std::to_string(int(v * 100 + 0.5)) + "%" : n(v), "end", 11);
  }
  for (double x : xticks) {
    line(p.X(x), p.y0 + p.ph, p.X(x), p.y0 + p.ph + 4, "black");
    text(p.X(x), p.y0 + p.ph + 16, n(x), "middle", 11);
  }
  if (!xlabel.empty()) text(p.x0 + p.pw / 2, p.y0 + p.ph + 32, xlabel);
  if (!ylabel.empty()) {
    double cy = p.y0 + p.ph / 2, cx = p.x0 - 42;
    text(cx, cy, ylabel, "middle", 12, "black", {{"transform", "rotate(-90 " + n(cx) + " " + n(cy) + ")"}});
  }
}

std::string Doc::str() const {
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << w_ << "\" height=\"" << h_
    << "\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    << o_.str() << "</svg>\n";
  return s.str();
}

}  // namespace strata::domain::plot
