// A small SVG canvas in data coordinates: equal-aspect or free axes with
// ticks and labels, polylines, circles, polygons and text. Enough for
// mechanisms, trajectories and curves; viewable in any browser.
#pragma once

#include <string>
#include <vector>

namespace mechsynth::apps {

struct Style {
  std::string stroke = "#222";
  double width = 1.5;  ///< [px]
  std::string fill = "none";
  double opacity = 1.0;
  std::string dash;    ///< e.g. "4 3"
};

class SvgCanvas {
 public:
  /// Data box [x0, x1] x [y0, y1] drawn into width x height pixels (plus
  /// margins); legend_width > 0 keeps that many pixels right of the plot for
  /// the legend, beside the data instead of over it.
  SvgCanvas(double x0, double x1, double y0, double y1, int width = 720, int height = 540, bool equal_aspect = true,
            int legend_width = 0);

  void polyline(const std::vector<double>& x, const std::vector<double>& y, const Style& s);
  void polygon(const std::vector<double>& x, const std::vector<double>& y, const Style& s);
  void circle(double x, double y, double radius_px, const Style& s);
  void triangle(double x, double y, double size_px, const Style& s);  ///< a ground pivot
  void text(double x, double y, const std::string& label, int size_px = 12, const std::string& anchor = "start");
  void title(const std::string& t);
  void axisLabels(const std::string& x, const std::string& y);
  /// Legend entries at the top right: inside the plot, or beside it when the canvas keeps a legend margin.
  void legend(const std::vector<std::pair<std::string, Style>>& entries);
  /// The legend margin `labels` need (about 6.6 px a character at 12 px sans-serif).
  static int legendWidth(const std::vector<std::string>& labels);
  std::string str() const;

 private:
  double px(double x) const;
  double py(double y) const;
  void axes();
  double x0_, x1_, y0_, y1_;
  int w_, h_, legend_w_;
  double sx_, sy_, ox_, oy_;
  std::string body_, title_, xlabel_, ylabel_;
};

/// One colour and dash per method (or curve) index, the same in every picture.
Style seriesStyle(size_t index, double width = 2.0);

/// Whole pictures (SvgCanvas::str) one under the other, in one picture.
std::string stackedSvg(const std::vector<std::string>& pictures);

/// Bounds of data with a relative margin: {lo, hi}.
std::pair<double, double> paddedRange(const std::vector<double>& v, double margin = 0.08);

}  // namespace mechsynth::apps
