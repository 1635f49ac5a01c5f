// The PNG writer of plots: the one part of analysis that links OpenImageIO.
#include "ballistic/analysis/plot_png.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include "ballistic/core/atomic_file.h"

namespace ballistic::analysis {
namespace {

namespace OIIO = OIIO_NAMESPACE;
constexpr const char* kFont = "DejaVuSans";

struct Range { double lo, hi; };

// Tick positions at 1, 2 or 5 times a power of ten, about `count` of them.
std::vector<double> ticks(Range r, int count) {
  const double raw = (r.hi - r.lo) / count;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  double step = p;
  for (double m : {1.0, 2.0, 5.0, 10.0}) if (m * p >= raw) { step = m * p; break; }
  std::vector<double> t;
  for (double v = std::ceil(r.lo / step) * step; v <= r.hi + 1e-9 * step; v += step) t.push_back(std::abs(v) < 1e-12 * step ? 0.0 : v);
  return t;
}

std::string label(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

class Canvas {
 public:
  Canvas(int w, int h) : buf_(OIIO::ImageSpec(w, h, 3, OIIO::TypeDesc::FLOAT)) {
    const float white[3] = {1, 1, 1};
    OIIO::ImageBufAlgo::fill(buf_, white);
  }
  void line(double x1, double y1, double x2, double y2, Colour c, int width = 1) {
    const float col[3] = {c.r, c.g, c.b};
    for (int o = 0; o < width; ++o) {
      const int d = o - width / 2;
      const bool steep = std::abs(y2 - y1) > std::abs(x2 - x1);
      OIIO::ImageBufAlgo::render_line(buf_, int(std::lround(x1 + (steep ? d : 0))), int(std::lround(y1 + (steep ? 0 : d))),
                                      int(std::lround(x2 + (steep ? d : 0))), int(std::lround(y2 + (steep ? 0 : d))), col);
    }
  }
  void disc(double cx, double cy, double r, Colour c, bool hollow) {
    const float col[3] = {c.r, c.g, c.b};
    for (int dy = int(-std::ceil(r)); dy <= int(std::ceil(r)); ++dy) {
      const double half = std::sqrt(std::max(0.0, r * r - dy * dy));
      if (half <= 0) continue;
      const int y = int(std::lround(cy + dy));
      if (hollow) {
        const double inner = r > 2.5 ? std::sqrt(std::max(0.0, (r - 1.6) * (r - 1.6) - dy * dy)) : 0.0;
        OIIO::ImageBufAlgo::render_line(buf_, int(std::lround(cx - half)), y, int(std::lround(cx - inner)), y, col);
        OIIO::ImageBufAlgo::render_line(buf_, int(std::lround(cx + inner)), y, int(std::lround(cx + half)), y, col);
      } else {
        OIIO::ImageBufAlgo::render_line(buf_, int(std::lround(cx - half)), y, int(std::lround(cx + half)), y, col);
      }
    }
  }
  void text(double x, double y, const std::string& s, int size, Colour c, OIIO::ImageBufAlgo::TextAlignX ax,
            OIIO::ImageBufAlgo::TextAlignY ay) {
    const float col[3] = {c.r, c.g, c.b};
    OIIO::ImageBufAlgo::render_text(buf_, int(x), int(y), s, size, kFont, col, ax, ay);  // no font: no text
  }
  void vertical_text(double x, double y, const std::string& s, int size, Colour c) {
    const OIIO::ROI box = OIIO::ImageBufAlgo::text_size(s, size, kFont);
    if (!box.defined()) return;
    OIIO::ImageBuf label(OIIO::ImageSpec(box.width() + 4, box.height() + 4, 3, OIIO::TypeDesc::FLOAT));
    const float white[3] = {1, 1, 1};
    OIIO::ImageBufAlgo::fill(label, white);
    const float col[3] = {c.r, c.g, c.b};
    OIIO::ImageBufAlgo::render_text(label, 2 - box.xbegin, 2 - box.ybegin, s, size, kFont, col);
    OIIO::ImageBuf turned = OIIO::ImageBufAlgo::rotate270(label);
    const int w = turned.spec().width, h = turned.spec().height;
    OIIO::ImageBufAlgo::paste(buf_, int(x) - w / 2, int(y) - h / 2, 0, 0, turned);
  }
  void write(const std::filesystem::path& path) {
    core::replace_file_atomically(path, [&](const std::filesystem::path& tmp) {
      if (!buf_.write(tmp.string(), OIIO::TypeDesc::UINT8)) throw std::runtime_error(path.string() + ": cannot be written (" + buf_.geterror() + ")");
    });
  }

 private:
  OIIO::ImageBuf buf_;
};

void draw_panel(Canvas& c, const Panel& p, int x0, int y0, int w, int h) {
  using AX = OIIO::ImageBufAlgo::TextAlignX;
  using AY = OIIO::ImageBufAlgo::TextAlignY;
  const int left = x0 + 90, right = x0 + w - 30, top = y0 + 50, bottom = y0 + h - 70;
  Range xr{INFINITY, -INFINITY}, yr{INFINITY, -INFINITY};
  const auto grow = [](Range& r, double v) { if (std::isfinite(v)) { r.lo = std::min(r.lo, v); r.hi = std::max(r.hi, v); } };
  for (const Series& s : p.series) {
    for (double v : s.x) grow(xr, v);
    for (double v : s.y) grow(yr, v);
  }
  for (const Marker& m : p.markers) {
    if (m.kind == Marker::Kind::Horizontal) grow(yr, m.value);
    else { grow(xr, m.value); if (m.kind == Marker::Kind::Interval) { grow(xr, m.low); grow(xr, m.high); grow(yr, m.at); } }
  }
  if (!std::isfinite(xr.lo)) xr = {0, 1};
  if (!std::isfinite(yr.lo)) yr = {0, 1};
  if (p.y_from_zero) yr.lo = std::min(yr.lo, 0.0);
  const auto pad = [](Range& r) {
    const double span = r.hi - r.lo > 0 ? r.hi - r.lo : std::max(1.0, std::abs(r.hi));
    r.lo -= 0.05 * span;
    r.hi += 0.05 * span;
  };
  pad(xr);
  pad(yr);
  const auto X = [&](double v) { return left + (v - xr.lo) / (xr.hi - xr.lo) * (right - left); };
  const auto Y = [&](double v) { return bottom - (v - yr.lo) / (yr.hi - yr.lo) * (bottom - top); };
  const Colour grid{0.88f, 0.88f, 0.88f};
  for (double t : ticks(xr, 8)) {
    c.line(X(t), top, X(t), bottom, grid);
    c.line(X(t), bottom, X(t), bottom + 6, kBlack);
    c.text(X(t), bottom + 10, label(t), 14, kBlack, AX::Center, AY::Top);
  }
  for (double t : ticks(yr, 6)) {
    c.line(left, Y(t), right, Y(t), grid);
    c.line(left - 6, Y(t), left, Y(t), kBlack);
    c.text(left - 10, Y(t), label(t), 14, kBlack, AX::Right, AY::Center);
  }
  c.line(left, top, left, bottom, kBlack, 2);
  c.line(left, bottom, right, bottom, kBlack, 2);
  c.text((left + right) / 2.0, y0 + 30, p.title, 18, kBlack, AX::Center, AY::Baseline);
  c.text((left + right) / 2.0, bottom + 40, p.x_label, 16, kBlack, AX::Center, AY::Top);
  c.vertical_text(x0 + 22, (top + bottom) / 2.0, p.y_label, 16, kBlack);

  for (const Marker& m : p.markers) {
    if (m.kind == Marker::Kind::Vertical) c.line(X(m.value), top, X(m.value), bottom, m.colour, 1);
    if (m.kind == Marker::Kind::Horizontal) c.line(left, Y(m.value), right, Y(m.value), m.colour, 1);
    if (m.kind == Marker::Kind::Interval) {
      c.line(X(m.low), Y(m.at), X(m.high), Y(m.at), m.colour, 3);
      c.line(X(m.low), Y(m.at) - 7, X(m.low), Y(m.at) + 7, m.colour, 2);
      c.line(X(m.high), Y(m.at) - 7, X(m.high), Y(m.at) + 7, m.colour, 2);
      c.disc(X(m.value), Y(m.at), 5, m.colour, false);
    }
  }
  double max_area = 0;
  for (const Series& s : p.series) for (double a : s.area) max_area = std::max(max_area, a);
  int legend = 0;
  for (const Series& s : p.series) {
    if (s.style == Series::Style::Line) {
      for (std::size_t i = 1; i < s.x.size(); ++i)
        if (std::isfinite(s.y[i - 1]) && std::isfinite(s.y[i])) c.line(X(s.x[i - 1]), Y(s.y[i - 1]), X(s.x[i]), Y(s.y[i]), s.colour, 2);
    } else {
      for (std::size_t i = 0; i < s.x.size(); ++i) {
        const double r = s.area.empty() || max_area <= 0 ? 4.0 : 1.5 + 5.5 * std::sqrt(s.area[i] / max_area);
        c.disc(X(s.x[i]), Y(s.y[i]), r, s.colour, i < s.hollow.size() && s.hollow[i]);
      }
    }
    if (!s.label.empty()) {
      const double ly = top + 14 + 20 * legend++;
      c.line(left + 14, ly, left + 38, ly, s.colour, 3);
      c.text(left + 46, ly, s.label, 14, kBlack, AX::Left, AY::Center);
    }
  }
  for (const Marker& m : p.markers)
    if (!m.label.empty()) {
      const double ly = top + 14 + 20 * legend++;
      c.line(left + 14, ly, left + 38, ly, m.colour, 3);
      c.text(left + 46, ly, m.label, 14, kBlack, AX::Left, AY::Center);
    }
}

}  // namespace

void write_png(const std::vector<Panel>& panels, const std::filesystem::path& path, int width, int panel_height) {
  if (panels.empty() || width < 200 || panel_height < 150) throw std::invalid_argument("plot: nothing to draw or too small");
  Canvas c(width, panel_height * static_cast<int>(panels.size()));
  for (std::size_t i = 0; i < panels.size(); ++i) draw_panel(c, panels[i], 0, static_cast<int>(i) * panel_height, width, panel_height);
  c.write(path);
}

}  // namespace ballistic::analysis
