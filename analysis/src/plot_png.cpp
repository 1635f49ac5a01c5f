// The PNG writer of plots: the one part of analysis that links OpenImageIO.
#include "ballistic/analysis/plot_png.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string_view>
#include <vector>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include "ballistic/core/atomic_file.h"

namespace ballistic::analysis {
namespace {

namespace OIIO = OIIO_NAMESPACE;
// The plots' font: DejaVu Sans, found once. Given only a name, the image library searches its
// font folders (every file under /usr/share/fonts) at each text it draws, which cost study 1's
// report 0.23 s of its 1.78 s. Without the file, the name (and its search) stays.
const std::string& font() {
  static const std::string path = [] {
    const std::vector<std::string> dirs = {"/usr/share/fonts/truetype/dejavu", "/usr/share/fonts", "/usr/local/share/fonts"};
    const std::string found = OIIO::Filesystem::searchpath_find("DejaVuSans.ttf", dirs, false, true);
    return found.empty() ? std::string("DejaVuSans") : found;
  }();
  return path;
}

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
  // 8 bits a channel, as the PNG is: a float canvas cost study 1's report 0.13 s in clearing
  // and converting, for the same pixels.
  Canvas(int w, int h) : buf_(OIIO::ImageSpec(w, h, 3, OIIO::TypeDesc::UINT8)) {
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
    OIIO::ImageBufAlgo::render_text(buf_, int(x), int(y), s, size, font(), col, ax, ay);  // no font: no text
  }
  void vertical_text(double x, double y, const std::string& s, int size, Colour c) {
    if (s.empty()) return;  // (an empty text's box is inverted: its width overflows)
    const OIIO::ROI box = OIIO::ImageBufAlgo::text_size(s, size, font());
    if (!box.defined() || box.xend <= box.xbegin || box.yend <= box.ybegin) return;
    OIIO::ImageBuf label(OIIO::ImageSpec(box.width() + 4, box.height() + 4, 3, OIIO::TypeDesc::UINT8));
    const float white[3] = {1, 1, 1};
    OIIO::ImageBufAlgo::fill(label, white);
    const float col[3] = {c.r, c.g, c.b};
    OIIO::ImageBufAlgo::render_text(label, 2 - box.xbegin, 2 - box.ybegin, s, size, font(), col);
    OIIO::ImageBuf turned = OIIO::ImageBufAlgo::rotate270(label);
    const int w = turned.spec().width, h = turned.spec().height;
    OIIO::ImageBufAlgo::paste(buf_, int(x) - w / 2, int(y) - h / 2, 0, 0, turned);
  }
  void write(const std::filesystem::path& path) {
    // Encoded in memory, then written by the atomic writer, which checks every write (the
    // image library's own file writes missed a full disk and left a truncated PNG).
    std::vector<unsigned char> png;
    OIIO::Filesystem::IOVecOutput memory(png);
    buf_.set_write_ioproxy(&memory);
    if (!buf_.write(path.string(), OIIO::TypeDesc::UINT8)) throw std::runtime_error(path.string() + ": cannot be encoded (" + buf_.geterror() + ")");
    core::write_file_atomically(path, std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
  }

 private:
  OIIO::ImageBuf buf_;
};

// Sizes of a panel's furniture: full-size panels, or compact ones for small multiples.
struct Layout {
  int left, right, top, bottom;  // margins, px
  int title, label, tick;        // font sizes, px
  int x_ticks, y_ticks;
  bool compact;
};

Layout layout_for(int w, int h) {
  if (w < 500 || h < 300) return {52, 10, 28, 40, 13, 11, 10, 4, 3, true};
  return {90, 30, 50, 70, 18, 16, 14, 8, 6, false};
}

// The labelled series and markers of a panel, as legend entries.
struct LegendEntry { std::string text; Colour colour; };
std::vector<LegendEntry> legend_entries(const Panel& p) {
  std::vector<LegendEntry> out;
  for (const Series& s : p.series) if (!s.label.empty()) out.push_back({s.label, s.colour});
  for (const Marker& m : p.markers) if (!m.label.empty()) out.push_back({m.label, m.colour});
  return out;
}

double text_width(const std::string& s, int size) {
  if (s.empty()) return 0;
  const OIIO::ROI box = OIIO::ImageBufAlgo::text_size(s, size, font());
  return box.defined() ? box.width() : 0.6 * size * static_cast<double>(s.size());
}

// Legend entries laid out in rows of `width` px: each entry's row and x offset.
struct Placed { int row; double x; };
std::vector<Placed> place_legend(const std::vector<LegendEntry>& entries, double width, int size) {
  std::vector<Placed> out;
  int row = 0;
  double x = 0;
  for (const LegendEntry& e : entries) {
    const double w = 34 + text_width(e.text, size) + 24;
    if (x > 0 && x + w > width) { ++row; x = 0; }
    out.push_back({row, x});
    x += w;
  }
  return out;
}

// The x and y ranges a panel shows: its series and markers (or its fixed y range), padded by 5 %.
std::pair<Range, Range> panel_ranges(const Panel& p) {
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
  if (std::isfinite(p.y_min) && std::isfinite(p.y_max) && p.y_max > p.y_min) yr = {p.y_min, p.y_max};
  const auto pad = [](Range& r) {
    const double span = r.hi - r.lo > 0 ? r.hi - r.lo : std::max(1.0, std::abs(r.hi));
    r.lo -= 0.05 * span;
    r.hi += 0.05 * span;
  };
  pad(xr);
  pad(yr);
  return {xr, yr};
}

void draw_panel(Canvas& c, const Panel& p, int x0, int y0, int w, int h) {
  using AX = OIIO::ImageBufAlgo::TextAlignX;
  using AY = OIIO::ImageBufAlgo::TextAlignY;
  const Layout l = layout_for(w, h);
  // The legend goes below the axes, never over the data (compact panels have none).
  const std::vector<LegendEntry> entries = l.compact ? std::vector<LegendEntry>{} : legend_entries(p);
  const std::vector<Placed> placed = place_legend(entries, w - l.left - l.right, l.tick);
  const int legend_rows = placed.empty() ? 0 : placed.back().row + 1;
  const int left = x0 + l.left, right = x0 + w - l.right, top = y0 + l.top, bottom = y0 + h - l.bottom - 22 * legend_rows;
  const std::pair<Range, Range> ranges = panel_ranges(p);  // (no structured binding: clang 14's lambdas cannot capture one)
  const Range xr = ranges.first, yr = ranges.second;
  const auto X = [&](double v) { return left + (v - xr.lo) / (xr.hi - xr.lo) * (right - left); };
  const auto Y = [&](double v) { return bottom - (v - yr.lo) / (yr.hi - yr.lo) * (bottom - top); };
  const Colour grid{0.88f, 0.88f, 0.88f};
  for (double t : ticks(xr, l.x_ticks)) {
    c.line(X(t), top, X(t), bottom, grid);
    c.line(X(t), bottom, X(t), bottom + 5, kBlack);
    c.text(X(t), bottom + 8, label(t), l.tick, kBlack, AX::Center, AY::Top);
  }
  for (double t : ticks(yr, l.y_ticks)) {
    c.line(left, Y(t), right, Y(t), grid);
    c.line(left - 5, Y(t), left, Y(t), kBlack);
    c.text(left - 8, Y(t), label(t), l.tick, kBlack, AX::Right, AY::Center);
  }
  c.line(left, top, left, bottom, kBlack, 2);
  c.line(left, bottom, right, bottom, kBlack, 2);
  c.text((left + right) / 2.0, y0 + l.top * 0.6, p.title, l.title, kBlack, AX::Center, AY::Baseline);
  c.text((left + right) / 2.0, bottom + (l.compact ? 22 : 40), p.x_label, l.label, kBlack, AX::Center, AY::Top);
  c.vertical_text(x0 + (l.compact ? 10 : 22), (top + bottom) / 2.0, p.y_label, l.label, kBlack);

  for (const Marker& m : p.markers) {
    if (!std::isfinite(m.value)) continue;  // no estimate: nothing drawn
    if (m.kind == Marker::Kind::Vertical) c.line(X(m.value), top, X(m.value), bottom, m.colour, 1);
    if (m.kind == Marker::Kind::Horizontal) c.line(left, Y(m.value), right, Y(m.value), m.colour, 1);
    if (m.kind == Marker::Kind::Interval) {
      if (std::isfinite(m.low) && std::isfinite(m.high)) {  // signed: an interval across zero is drawn across it
        c.line(X(m.low), Y(m.at), X(m.high), Y(m.at), m.colour, 3);
        c.line(X(m.low), Y(m.at) - 7, X(m.low), Y(m.at) + 7, m.colour, 2);
        c.line(X(m.high), Y(m.at) - 7, X(m.high), Y(m.at) + 7, m.colour, 2);
      }
      c.disc(X(m.value), Y(m.at), 5, m.colour, false);
    }
  }
  const double largest = l.compact ? 3.5 : 7.0;  // the largest point's radius, px
  for (const Series& s : p.series) {
    if (s.style == Series::Style::Line) {
      for (std::size_t i = 1; i < s.x.size(); ++i)
        if (std::isfinite(s.y[i - 1]) && std::isfinite(s.y[i])) c.line(X(s.x[i - 1]), Y(s.y[i - 1]), X(s.x[i]), Y(s.y[i]), s.colour, l.compact ? 1 : 2);
    } else {
      double max_area = 0;  // each series' largest point is drawn at full size
      for (double a : s.area) max_area = std::max(max_area, a);
      for (std::size_t i = 0; i < s.x.size(); ++i) {
        if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
        const double r = s.area.empty() || max_area <= 0 ? largest * 0.55 : 1.5 + (largest - 1.5) * std::sqrt(s.area[i] / max_area);
        c.disc(X(s.x[i]), Y(s.y[i]), r, s.colour, i < s.hollow.size() && s.hollow[i]);
      }
    }
  }
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const double lx = left + placed[i].x, ly = y0 + h - 16 - 22 * (legend_rows - 1 - placed[i].row);
    c.line(lx, ly, lx + 24, ly, entries[i].colour, 3);
    c.text(lx + 32, ly, entries[i].text, l.tick, kBlack, AX::Left, AY::Center);
  }
}

}  // namespace

void write_png(const std::vector<Panel>& panels, const std::filesystem::path& path, int width, int panel_height, int columns) {
  if (columns < 1) throw std::invalid_argument("plot: columns must be at least 1");
  const int panel_width = width / columns;
  if (panels.empty() || panel_width < 200 || panel_height < 150) throw std::invalid_argument("plot: nothing to draw or too small");
  const int rows = (static_cast<int>(panels.size()) + columns - 1) / columns;
  // Compact panels (small multiples) have no legends of their own: the first one's goes in a
  // strip above them all.
  const Layout l = layout_for(panel_width, panel_height);
  const std::vector<LegendEntry> key = l.compact ? legend_entries(panels.front()) : std::vector<LegendEntry>{};
  const std::vector<Placed> placed = place_legend(key, width - 2 * l.left, l.tick);
  const int strip = placed.empty() ? 0 : 22 * (placed.back().row + 1) + 6;
  Canvas c(width, panel_height * rows + strip);
  for (std::size_t i = 0; i < key.size(); ++i) {
    const double lx = l.left + placed[i].x, ly = 14 + 22 * placed[i].row;
    c.line(lx, ly, lx + 24, ly, key[i].colour, 3);
    c.text(lx + 32, ly, key[i].text, l.tick, kBlack, OIIO::ImageBufAlgo::TextAlignX::Left, OIIO::ImageBufAlgo::TextAlignY::Center);
  }
  for (std::size_t i = 0; i < panels.size(); ++i) {
    const int row = static_cast<int>(i) / columns, column = static_cast<int>(i) % columns;
    draw_panel(c, panels[i], column * panel_width, strip + row * panel_height, panel_width, panel_height);
  }
  c.write(path);
}

}  // namespace ballistic::analysis
