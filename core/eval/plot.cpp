#include "core/eval/plot.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "core/io/image_io.h"
#include "core/types/error.h"

namespace vklabel::eval {

namespace {

struct Rgb {
  uint8_t r, g, b;
};
constexpr Rgb kWhite{255, 255, 255}, kBlack{0, 0, 0}, kGrid{225, 225, 225}, kGrey{120, 120, 120};
constexpr Rgb kGtColour{31, 119, 180}, kEstColour{255, 127, 14}, kErrorColour{214, 39, 40};

// 5x7 glyphs, one byte per row, bit 4 = leftmost column. Lower case is drawn as upper case.
struct Glyph {
  char c;
  std::array<uint8_t, 7> rows;
};
constexpr Glyph kFont[] = {
    {'0', {0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E}}, {'1', {0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E}},
    {'2', {0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F}}, {'3', {0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E}},
    {'4', {0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02}}, {'5', {0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E}},
    {'6', {0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E}}, {'7', {0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08}},
    {'8', {0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E}}, {'9', {0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C}},
    {'A', {0x0E, 0x11, 0x11, 0x11, 0x1F, 0x11, 0x11}}, {'B', {0x1E, 0x11, 0x11, 0x1E, 0x11, 0x11, 0x1E}},
    {'C', {0x0E, 0x11, 0x10, 0x10, 0x10, 0x11, 0x0E}}, {'D', {0x1C, 0x12, 0x11, 0x11, 0x11, 0x12, 0x1C}},
    {'E', {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x1F}}, {'F', {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x10}},
    {'G', {0x0E, 0x11, 0x10, 0x17, 0x11, 0x11, 0x0F}}, {'H', {0x11, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11}},
    {'I', {0x0E, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E}}, {'J', {0x07, 0x02, 0x02, 0x02, 0x02, 0x12, 0x0C}},
    {'K', {0x11, 0x12, 0x14, 0x18, 0x14, 0x12, 0x11}}, {'L', {0x10, 0x10, 0x10, 0x10, 0x10, 0x10, 0x1F}},
    {'M', {0x11, 0x1B, 0x15, 0x15, 0x11, 0x11, 0x11}}, {'N', {0x11, 0x11, 0x19, 0x15, 0x13, 0x11, 0x11}},
    {'O', {0x0E, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E}}, {'P', {0x1E, 0x11, 0x11, 0x1E, 0x10, 0x10, 0x10}},
    {'Q', {0x0E, 0x11, 0x11, 0x11, 0x15, 0x12, 0x0D}}, {'R', {0x1E, 0x11, 0x11, 0x1E, 0x14, 0x12, 0x11}},
    {'S', {0x0F, 0x10, 0x10, 0x0E, 0x01, 0x01, 0x1E}}, {'T', {0x1F, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04}},
    {'U', {0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E}}, {'V', {0x11, 0x11, 0x11, 0x11, 0x11, 0x0A, 0x04}},
    {'W', {0x11, 0x11, 0x11, 0x15, 0x15, 0x15, 0x0A}}, {'X', {0x11, 0x11, 0x0A, 0x04, 0x0A, 0x11, 0x11}},
    {'Y', {0x11, 0x11, 0x11, 0x0A, 0x04, 0x04, 0x04}}, {'Z', {0x1F, 0x01, 0x02, 0x04, 0x08, 0x10, 0x1F}},
    {'.', {0x00, 0x00, 0x00, 0x00, 0x00, 0x0C, 0x0C}}, {'-', {0x00, 0x00, 0x00, 0x1F, 0x00, 0x00, 0x00}},
    {':', {0x00, 0x0C, 0x0C, 0x00, 0x0C, 0x0C, 0x00}}, {'_', {0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x1F}},
    {'[', {0x0E, 0x08, 0x08, 0x08, 0x08, 0x08, 0x0E}}, {']', {0x0E, 0x02, 0x02, 0x02, 0x02, 0x02, 0x0E}},
    {'(', {0x02, 0x04, 0x08, 0x08, 0x08, 0x04, 0x02}}, {')', {0x08, 0x04, 0x02, 0x02, 0x02, 0x04, 0x08}},
    {'/', {0x00, 0x01, 0x02, 0x04, 0x08, 0x10, 0x00}}, {',', {0x00, 0x00, 0x00, 0x00, 0x0C, 0x04, 0x08}},
    {'=', {0x00, 0x00, 0x1F, 0x00, 0x1F, 0x00, 0x00}}, {'+', {0x00, 0x04, 0x04, 0x1F, 0x04, 0x04, 0x00}},
};
constexpr int kScale = 2;                  // font pixels per glyph pixel
constexpr int kAdvance = 6 * kScale;       // glyph width + 1 column gap
constexpr int kTextHeight = 7 * kScale;

const Glyph* findGlyph(char c) {
  c = char(std::toupper(static_cast<unsigned char>(c)));
  for (const Glyph& g : kFont)
    if (g.c == c) return &g;
  return nullptr;  // blank (space and anything not in the font)
}

int textWidth(const std::string& s) { return s.empty() ? 0 : int(s.size()) * kAdvance - kScale; }

class Canvas {
 public:
  Canvas(int w, int h) : img_(w, h, 255) {}
  ImageRgb8 take() { return std::move(img_); }

  void pixel(int x, int y, Rgb c) {
    if (x < 0 || y < 0 || x >= img_.width || y >= img_.height) return;
    img_.at(x, y, 0) = c.r;
    img_.at(x, y, 1) = c.g;
    img_.at(x, y, 2) = c.b;
  }
  void fill(int x0, int y0, int x1, int y1, Rgb c) {
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) pixel(x, y, c);
  }
  void rect(int x0, int y0, int x1, int y1, Rgb c) {
    line(x0, y0, x1, y0, c, 1);
    line(x0, y1, x1, y1, c, 1);
    line(x0, y0, x0, y1, c, 1);
    line(x1, y0, x1, y1, c, 1);
  }
  // Bresenham; `dash` > 0 draws dash-pixel-long dashes.
  void line(int x0, int y0, int x1, int y1, Rgb c, int thickness, int dash = 0) {
    const int dx = std::abs(x1 - x0), dy = -std::abs(y1 - y0);
    const int sx = x0 < x1 ? 1 : -1, sy = y0 < y1 ? 1 : -1;
    int err = dx + dy, step = 0;
    while (true) {
      if (dash == 0 || (step++ / dash) % 2 == 0) fill(x0, y0, x0 + thickness - 1, y0 + thickness - 1, c);
      if (x0 == x1 && y0 == y1) break;
      const int e2 = 2 * err;
      if (e2 >= dy) { err += dy; x0 += sx; }
      if (e2 <= dx) { err += dx; y0 += sy; }
    }
  }
  // Text with its top-left corner at (x, y); `vertical` reads bottom to top, (x, y) then being
  // the bottom-left corner.
  void text(int x, int y, const std::string& s, Rgb c, bool vertical = false) {
    for (size_t k = 0; k < s.size(); ++k) {
      const Glyph* g = findGlyph(s[k]);
      if (!g) continue;
      for (int gy = 0; gy < 7; ++gy)
        for (int gx = 0; gx < 5; ++gx) {
          if (!(g->rows[gy] >> (4 - gx) & 1)) continue;
          const int u = int(k) * kAdvance + gx * kScale, v = gy * kScale;
          if (vertical)
            fill(x + v, y - u - kScale + 1, x + v + kScale - 1, y - u, c);
          else
            fill(x + u, y + v, x + u + kScale - 1, y + v + kScale - 1, c);
        }
    }
  }

 private:
  ImageRgb8 img_;
};

// A "nice" tick step (1, 2 or 5 times a power of ten) giving about `target` ticks over `range`.
double niceStep(double range, int target) {
  const double raw = range / target;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0})
    if (raw <= m * p) return m * p;
  return 10.0 * p;
}

std::string formatTick(double v, double step) {
  const int decimals = std::max(0, int(-std::floor(std::log10(step) + 1e-9)));
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, std::abs(v) < step * 1e-6 ? 0.0 : v);
  return buf;
}

// Data-to-pixel mapping of one panel: [x0, x1] x [y0, y1] onto the pixel box, y up.
struct Axes {
  int left, top, right, bottom;
  double x0, x1, y0, y1;
  int px(double x) const { return left + int(std::lround((x - x0) / (x1 - x0) * (right - left))); }
  int py(double y) const { return bottom - int(std::lround((y - y0) / (y1 - y0) * (bottom - top))); }
};

// Frame, grid, tick labels and axis names of a panel.
void drawAxes(Canvas& cv, const Axes& a, const std::string& x_name, const std::string& y_name) {
  const double xs = niceStep(a.x1 - a.x0, 8), ys = niceStep(a.y1 - a.y0, 6);
  for (double x = std::ceil(a.x0 / xs) * xs; x <= a.x1 + 1e-9 * xs; x += xs) {
    const int p = a.px(x);
    cv.line(p, a.top, p, a.bottom, kGrid, 1);
    cv.line(p, a.bottom, p, a.bottom + 5, kBlack, 1);
    const std::string label = formatTick(x, xs);
    cv.text(p - textWidth(label) / 2, a.bottom + 9, label, kBlack);
  }
  for (double y = std::ceil(a.y0 / ys) * ys; y <= a.y1 + 1e-9 * ys; y += ys) {
    const int p = a.py(y);
    cv.line(a.left, p, a.right, p, kGrid, 1);
    cv.line(a.left - 5, p, a.left, p, kBlack, 1);
    const std::string label = formatTick(y, ys);
    cv.text(a.left - 9 - textWidth(label), p - kTextHeight / 2, label, kBlack);
  }
  cv.rect(a.left, a.top, a.right, a.bottom, kBlack);
  cv.text((a.left + a.right - textWidth(x_name)) / 2, a.bottom + 9 + kTextHeight + 8, x_name, kBlack);
  cv.text(8, (a.top + a.bottom + textWidth(y_name)) / 2, y_name, kBlack, true);
}

// Polyline clipped to the panel by skipping segments with an end outside it.
void drawPolyline(Canvas& cv, const Axes& a, const std::vector<double>& xs, const std::vector<double>& ys, Rgb c,
                  int thickness = 2) {
  for (size_t i = 1; i < xs.size(); ++i) {
    const int x0 = a.px(xs[i - 1]), y0 = a.py(ys[i - 1]), x1 = a.px(xs[i]), y1 = a.py(ys[i]);
    auto inside = [&](int x, int y) { return x >= a.left && x < a.right && y > a.top && y <= a.bottom; };
    if (inside(x0, y0) && inside(x1, y1)) cv.line(x0, y0, x1, y1, c, thickness);
  }
}

const char* axisName(int axis) { return axis == 0 ? "X" : axis == 1 ? "Y" : "Z"; }

void drawTopView(Canvas& cv, const EvaluationPlot& plot, int left, int top, int right, int bottom) {
  // The two axes along which the ground truth spreads most; the wider one runs horizontally.
  Eigen::Vector3d lo = plot.gt_positions.front(), hi = lo;
  for (const auto& p : plot.gt_positions) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const Eigen::Vector3d spread = hi - lo;
  int h = 0;
  for (int k = 1; k < 3; ++k)
    if (spread(k) > spread(h)) h = k;
  int v = (h == 0) ? 1 : 0;
  for (int k = 0; k < 3; ++k)
    if (k != h && spread(k) > spread(v)) v = k;

  // Bounds of both trajectories, padded, then widened along one axis for equal aspect.
  double x0 = lo(h), x1 = hi(h), y0 = lo(v), y1 = hi(v);
  for (const auto& p : plot.est_positions) {
    x0 = std::min(x0, p(h)); x1 = std::max(x1, p(h));
    y0 = std::min(y0, p(v)); y1 = std::max(y1, p(v));
  }
  const double pad = 0.05 * std::max({x1 - x0, y1 - y0, 1e-3});
  x0 -= pad; x1 += pad; y0 -= pad; y1 += pad;
  const double metres_per_px = std::max((x1 - x0) / (right - left), (y1 - y0) / (bottom - top));
  const double cx = 0.5 * (x0 + x1), cy = 0.5 * (y0 + y1);
  const Axes a{left, top, right, bottom,
               cx - 0.5 * metres_per_px * (right - left), cx + 0.5 * metres_per_px * (right - left),
               cy - 0.5 * metres_per_px * (bottom - top), cy + 0.5 * metres_per_px * (bottom - top)};
  drawAxes(cv, a, std::string(axisName(h)) + " [M]", std::string(axisName(v)) + " [M]");

  auto project = [&](const std::vector<Eigen::Vector3d>& ps, std::vector<double>& xs, std::vector<double>& ys) {
    for (const auto& p : ps) {
      xs.push_back(p(h));
      ys.push_back(p(v));
    }
  };
  std::vector<double> gx, gy, ex, ey;
  project(plot.gt_positions, gx, gy);
  project(plot.est_positions, ex, ey);
  // Ground truth wider, so it still shows where the estimate lies on top of it.
  drawPolyline(cv, a, gx, gy, kGtColour, 3);
  drawPolyline(cv, a, ex, ey, kEstColour, 2);

  // Legend, top right inside the panel.
  const std::string gt_label = "GROUND TRUTH", est_label = "ESTIMATE (ALIGNED)";
  const int lw = 40 + 10 + textWidth(est_label) + 12, lx = right - lw - 10, ly = top + 10;
  cv.fill(lx, ly, lx + lw, ly + 2 * kTextHeight + 24, kWhite);
  cv.rect(lx, ly, lx + lw, ly + 2 * kTextHeight + 24, kGrey);
  int row = ly + 8;
  for (const auto& [label, colour] : {std::pair{gt_label, kGtColour}, std::pair{est_label, kEstColour}}) {
    cv.line(lx + 8, row + kTextHeight / 2, lx + 48, row + kTextHeight / 2, colour, 3);
    cv.text(lx + 58, row, label, kBlack);
    row += kTextHeight + 8;
  }
  const std::string heading = std::string("TOP VIEW (") + axisName(h) + "-" + axisName(v) + " PLANE)";
  cv.text(left, top - kTextHeight - 8, heading, kBlack);
}

void drawErrorCurve(Canvas& cv, const EvaluationPlot& plot, int left, int top, int right, int bottom) {
  const auto [tmin, tmax] = std::minmax_element(plot.times.begin(), plot.times.end());
  const double emax = *std::max_element(plot.errors.begin(), plot.errors.end());
  const double t0 = *tmin, t1 = std::max(*tmax, t0 + 1e-3);
  const Axes a{left, top, right, bottom, t0, t1, 0.0, std::max(emax * 1.08, 1e-3)};
  drawAxes(cv, a, "TIME [S]", plot.error_name + " [" + plot.error_unit + "]");

  double sse = 0.0;
  for (double e : plot.errors) sse += e * e;
  const double rmse = std::sqrt(sse / double(plot.errors.size()));
  const int ry = a.py(rmse);
  cv.line(left, ry, right, ry, kGrey, 1, 6);
  drawPolyline(cv, a, plot.times, plot.errors, kErrorColour);

  // Key for the dashed line, above the panel's right end.
  char label[64];
  std::snprintf(label, sizeof label, "RMSE %.3g %s", rmse, plot.error_unit.c_str());
  const int ky = top - kTextHeight - 8, kx = right - textWidth(label);
  cv.line(kx - 40, ky + kTextHeight / 2, kx - 8, ky + kTextHeight / 2, kGrey, 2, 6);
  cv.text(kx, ky, label, kGrey);
  cv.text(left, ky, plot.error_name + " OVER TIME", kBlack);
}

}  // namespace

ImageRgb8 renderEvaluationPlot(const EvaluationPlot& plot, int width, int height) {
  VKL_CHECK(!plot.gt_positions.empty() && !plot.est_positions.empty())
      << "plot: both trajectories need at least one position";
  VKL_CHECK(!plot.errors.empty() && plot.times.size() == plot.errors.size())
      << "plot: need as many times as errors (got " << plot.times.size() << " and " << plot.errors.size() << ")";
  VKL_CHECK(width >= 400 && height >= 400) << "plot: " << width << "x" << height << " is too small";
  Canvas cv(width, height);

  // Title: one row per '\n'-separated line, each cut to the width.
  const size_t max_chars = size_t((width - 20) / kAdvance);
  int y = 8;
  for (size_t start = 0; start <= plot.title.size();) {
    size_t end = plot.title.find('\n', start);
    if (end == std::string::npos) end = plot.title.size();
    std::string line = plot.title.substr(start, end - start);
    if (line.size() > max_chars) line = line.substr(0, max_chars - 2) + "..";
    cv.text(10, y, line, kBlack);
    y += kTextHeight + 8;
    start = end + 1;
  }

  // About 60 % of the height for the top view, the rest for the error curve.
  const int left = 120, right = width - 25;
  const int top1 = y + kTextHeight + 14, bottom1 = int(height * 0.62);
  const int top2 = bottom1 + 80, bottom2 = height - 70;
  drawTopView(cv, plot, left, top1, right, bottom1);
  drawErrorCurve(cv, plot, left, top2, right, bottom2);
  return cv.take();
}

void writeEvaluationPlot(const std::string& path, const EvaluationPlot& plot) {
  io::writePngRgb8(path, renderEvaluationPlot(plot));
}

ImageRgb8 renderBarChart(const BarChart& chart, int width, int height) {
  VKL_CHECK(!chart.values.empty() && chart.labels.size() == chart.values.size())
      << "bar chart: need as many labels as values (got " << chart.labels.size() << " and " << chart.values.size() << ")";
  VKL_CHECK(width >= 300 && height >= 300) << "bar chart: " << width << "x" << height << " is too small";
  Canvas cv(width, height);
  cv.text(10, 8, chart.title, kBlack);
  size_t longest = 0;
  for (const std::string& l : chart.labels) longest = std::max(longest, l.size());
  // Labels stand vertically under their bars; the panel leaves them room, up to 20 characters.
  const std::string::size_type max_chars = 20;
  const int left = 110, right = width - 20, top = 8 + kTextHeight + 24;
  const int bottom = height - 24 - textWidth(std::string(std::min(longest, max_chars), 'X'));
  const double vmax = std::max(*std::max_element(chart.values.begin(), chart.values.end()), 1e-9) * 1.08;
  const Axes a{left, top, right, bottom, 0.0, double(chart.values.size()), 0.0, vmax};
  const double ys = niceStep(vmax, 6);
  for (double y = 0; y <= vmax + 1e-9 * ys; y += ys) {
    const int p = a.py(y);
    cv.line(left, p, right, p, kGrid, 1);
    const std::string label = formatTick(y, ys);
    cv.text(left - 9 - textWidth(label), p - kTextHeight / 2, label, kBlack);
  }
  const int bar = std::max(1, (right - left) / int(chart.values.size()));
  for (size_t i = 0; i < chart.values.size(); ++i) {
    const int x0 = a.px(double(i)) + bar / 8, x1 = a.px(double(i + 1)) - bar / 8;
    if (chart.values[i] > 0) cv.fill(x0, a.py(chart.values[i]), std::max(x0, x1), bottom, kGtColour);
    std::string label = chart.labels[i];
    if (label.size() > max_chars) label = label.substr(0, max_chars - 2) + "..";
    cv.text((x0 + x1) / 2 - kTextHeight / 2, bottom + 8 + textWidth(label), label, kBlack, true);
  }
  cv.rect(left, top, right, bottom, kBlack);
  cv.text(8, (top + bottom + textWidth(chart.y_name)) / 2, chart.y_name, kBlack, true);
  return cv.take();
}

void writeBarChart(const std::string& path, const BarChart& chart) { io::writePngRgb8(path, renderBarChart(chart)); }

}  // namespace vklabel::eval
