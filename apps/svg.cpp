#include "apps/svg.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace mechsynth::apps {

namespace {
constexpr int kLeft = 70, kRight = 20, kTop = 40, kBottom = 50;

std::string esc(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '&') o += "&amp;";
    else o += c;
  }
  return o;
}
std::string number(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}
std::string style(const Style& s) {
  std::ostringstream os;
  os << "stroke=\"" << s.stroke << "\" stroke-width=\"" << s.width << "\" fill=\"" << s.fill << "\"";
  if (s.opacity < 1.0) os << " opacity=\"" << s.opacity << "\"";
  if (!s.dash.empty()) os << " stroke-dasharray=\"" << s.dash << "\"";
  return os.str();
}
// "nice" tick step for a span
double niceStep(double span, int target) {
  const double raw = span / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * mag >= raw) return m * mag;
  return 10 * mag;
}
}  // namespace

std::string stackedSvg(const std::vector<std::string>& pictures) {
  // each picture's size from its opening tag, as str() writes it
  auto attribute = [](const std::string& svg, const std::string& name) {
    const size_t at = svg.find(name + "=\"") + name.size() + 2;
    return std::stoi(svg.substr(at, svg.find('"', at) - at));
  };
  std::ostringstream body;
  int width = 0, height = 0;
  for (const std::string& p : pictures) {
    body << "<svg y=\"" << height << "\"" << p.substr(4);
    width = std::max(width, attribute(p, "width")), height += attribute(p, "height");
  }
  std::ostringstream os;
  os << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width << "\" height=\"" << height << "\" viewBox=\"0 0 "
     << width << ' ' << height << "\">\n" << body.str() << "</svg>\n";
  return os.str();
}

std::pair<double, double> paddedRange(const std::vector<double>& v, double margin) {
  double lo = 0.0, hi = 1.0;
  bool any = false;
  for (double x : v) {
    if (!std::isfinite(x)) continue;
    lo = any ? std::min(lo, x) : x;
    hi = any ? std::max(hi, x) : x;
    any = true;
  }
  if (!any) return {0.0, 1.0};
  double span = hi - lo;
  if (span <= 0) span = std::max(1.0, std::abs(hi));
  return {lo - margin * span, hi + margin * span};
}

SvgCanvas::SvgCanvas(double x0, double x1, double y0, double y1, int width, int height, bool equal_aspect,
                     int legend_width)
    : x0_(x0), x1_(x1), y0_(y0), y1_(y1), w_(width + legend_width), h_(height), legend_w_(legend_width) {
  if (!(x1_ > x0_)) x1_ = x0_ + 1;
  if (!(y1_ > y0_)) y1_ = y0_ + 1;
  const double pw = width - kLeft - kRight, ph = h_ - kTop - kBottom;
  sx_ = pw / (x1_ - x0_);
  sy_ = ph / (y1_ - y0_);
  if (equal_aspect) {
    const double s = std::min(sx_, sy_);
    // widen the data box so that one unit is the same length on both axes
    const double cx = 0.5 * (x0_ + x1_), cy = 0.5 * (y0_ + y1_);
    x0_ = cx - 0.5 * pw / s, x1_ = cx + 0.5 * pw / s;
    y0_ = cy - 0.5 * ph / s, y1_ = cy + 0.5 * ph / s;
    sx_ = sy_ = s;
  }
  ox_ = kLeft;
  oy_ = kTop + ph;
}

double SvgCanvas::px(double x) const { return ox_ + (x - x0_) * sx_; }
double SvgCanvas::py(double y) const { return oy_ - (y - y0_) * sy_; }

void SvgCanvas::polyline(const std::vector<double>& x, const std::vector<double>& y, const Style& s) {
  std::ostringstream os;
  os << "<polyline " << style(s) << " stroke-linejoin=\"round\" points=\"";
  for (size_t k = 0; k < std::min(x.size(), y.size()); ++k)
    if (std::isfinite(x[k]) && std::isfinite(y[k])) os << number(px(x[k])) << ',' << number(py(y[k])) << ' ';
  os << "\"/>\n";
  body_ += os.str();
}

void SvgCanvas::polygon(const std::vector<double>& x, const std::vector<double>& y, const Style& s) {
  std::ostringstream os;
  os << "<polygon " << style(s) << " stroke-linejoin=\"round\" points=\"";
  for (size_t k = 0; k < std::min(x.size(), y.size()); ++k) os << number(px(x[k])) << ',' << number(py(y[k])) << ' ';
  os << "\"/>\n";
  body_ += os.str();
}

void SvgCanvas::circle(double x, double y, double r, const Style& s) {
  body_ += "<circle cx=\"" + number(px(x)) + "\" cy=\"" + number(py(y)) + "\" r=\"" + number(r) + "\" " + style(s) + "/>\n";
}

void SvgCanvas::triangle(double x, double y, double size, const Style& s) {
  const double X = px(x), Y = py(y);
  body_ += "<polygon points=\"" + number(X) + "," + number(Y) + " " + number(X - size) + "," + number(Y + 1.6 * size) + " " +
           number(X + size) + "," + number(Y + 1.6 * size) + "\" " + style(s) + "/>\n";
}

void SvgCanvas::text(double x, double y, const std::string& label, int size, const std::string& anchor) {
  body_ += "<text x=\"" + number(px(x) + 4) + "\" y=\"" + number(py(y) - 4) + "\" font-size=\"" + std::to_string(size) +
           "\" text-anchor=\"" + anchor + "\" font-family=\"sans-serif\">" + esc(label) + "</text>\n";
}

void SvgCanvas::title(const std::string& t) { title_ = t; }
void SvgCanvas::axisLabels(const std::string& x, const std::string& y) { xlabel_ = x, ylabel_ = y; }

int SvgCanvas::legendWidth(const std::vector<std::string>& labels) {
  size_t chars = 0;
  for (const auto& l : labels) chars = std::max(chars, l.size());
  return static_cast<int>(56 + 7.0 * static_cast<double>(chars));
}

Style seriesStyle(size_t index, double width) {
  static const char* colours[] = {"#d62728", "#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e",
                                  "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
  static const char* dashes[] = {"", "6 3", "2 2", "8 3 2 3"};
  return {colours[index % 10], width, "none", 1.0, dashes[(index / 10) % 4]};
}

void SvgCanvas::legend(const std::vector<std::pair<std::string, Style>>& entries) {
  // sized to the longest label (about 6.6 px per character at 12 px sans-serif), on a white box
  size_t chars = 0;
  for (const auto& e : entries) chars = std::max(chars, e.first.size());
  const double width = 40 + 6.6 * static_cast<double>(chars);
  const double x = legend_w_ > 0 ? w_ - legend_w_ - kRight + 14 : std::max<double>(kLeft + 4, w_ - kRight - 6 - width);
  body_ += "<rect x=\"" + number(x - 6) + "\" y=\"" + number(kTop + 2) + "\" width=\"" + number(width + 6) + "\" height=\"" +
           number(16.0 * static_cast<double>(entries.size()) + 6) + "\" fill=\"white\" opacity=\"0.85\"/>\n";
  double y = kTop + 14;
  for (const auto& [label, s] : entries) {
    body_ += "<line x1=\"" + number(x) + "\" y1=\"" + number(y - 4) + "\" x2=\"" + number(x + 24) + "\" y2=\"" + number(y - 4) +
             "\" " + style(s) + "/>\n";
    body_ += "<text x=\"" + number(x + 30) + "\" y=\"" + number(y) + "\" font-size=\"12\" font-family=\"sans-serif\">" +
             esc(label) + "</text>\n";
    y += 16;
  }
}

std::string SvgCanvas::str() const {
  std::ostringstream os;
  os << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << w_ << "\" height=\"" << h_ << "\" viewBox=\"0 0 " << w_
     << ' ' << h_ << "\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  // axes: frame, ticks, grid
  const double l = kLeft, r = w_ - legend_w_ - kRight, t = kTop, b = h_ - kBottom;
  os << "<rect x=\"" << l << "\" y=\"" << t << "\" width=\"" << r - l << "\" height=\"" << b - t
     << "\" fill=\"none\" stroke=\"#888\"/>\n";
  auto ticks = [&](double lo, double hi, bool xAxis) {
    const double step = niceStep(hi - lo, xAxis ? 8 : 6);
    for (double v = std::ceil(lo / step) * step; v <= hi + 1e-9 * step; v += step) {
      const double vv = std::abs(v) < 1e-12 * step ? 0.0 : v;
      if (xAxis) {
        const double X = px(vv);
        os << "<line x1=\"" << X << "\" y1=\"" << t << "\" x2=\"" << X << "\" y2=\"" << b
           << "\" stroke=\"#eee\"/>\n<text x=\"" << X << "\" y=\"" << b + 16
           << "\" font-size=\"11\" text-anchor=\"middle\" font-family=\"sans-serif\">" << number(vv) << "</text>\n";
      } else {
        const double Y = py(vv);
        os << "<line x1=\"" << l << "\" y1=\"" << Y << "\" x2=\"" << r << "\" y2=\"" << Y
           << "\" stroke=\"#eee\"/>\n<text x=\"" << l - 6 << "\" y=\"" << Y + 4
           << "\" font-size=\"11\" text-anchor=\"end\" font-family=\"sans-serif\">" << number(vv) << "</text>\n";
      }
    }
  };
  ticks(x0_, x1_, true);
  ticks(y0_, y1_, false);
  if (!title_.empty())
    os << "<text x=\"" << w_ / 2 << "\" y=\"24\" font-size=\"15\" text-anchor=\"middle\" font-family=\"sans-serif\">"
       << esc(title_) << "</text>\n";
  if (!xlabel_.empty())
    os << "<text x=\"" << (l + r) / 2 << "\" y=\"" << h_ - 12
       << "\" font-size=\"12\" text-anchor=\"middle\" font-family=\"sans-serif\">" << esc(xlabel_) << "</text>\n";
  if (!ylabel_.empty())
    os << "<text x=\"16\" y=\"" << (t + b) / 2 << "\" font-size=\"12\" text-anchor=\"middle\" transform=\"rotate(-90 16 "
       << (t + b) / 2 << ")\" font-family=\"sans-serif\">" << esc(ylabel_) << "</text>\n";
  os << "<g>\n" << body_ << "</g>\n</svg>\n";
  return os.str();
}

}  // namespace mechsynth::apps
