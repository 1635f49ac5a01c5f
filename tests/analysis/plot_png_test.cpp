// Plots drawn: an interval across zero is drawn across it, and NaNs are not drawn.
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <vector>

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include "ballistic/analysis/plot_png.h"

using namespace ballistic::analysis;
namespace fs = std::filesystem;

namespace {

// The x pixel columns of a PNG that hold pure red (the interval's colour here) in any row.
std::vector<int> red_columns(const fs::path& png) {
  auto in = OIIO::ImageInput::open(png.string());
  EXPECT_TRUE(in);
  const OIIO::ImageSpec& spec = in->spec();
  std::vector<unsigned char> pixels(static_cast<std::size_t>(spec.width) * spec.height * spec.nchannels);
  in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::UINT8, pixels.data());
  std::vector<int> out;
  for (int x = 0; x < spec.width; ++x)
    for (int y = 0; y < spec.height; ++y) {
      const unsigned char* p = &pixels[(static_cast<std::size_t>(y) * spec.width + x) * spec.nchannels];
      if (p[0] == 255 && p[1] == 0 && p[2] == 0) { out.push_back(x); break; }
    }
  return out;
}

// A panel whose x axis runs from -1 to 1 (a grey line), with an interval marker.
Panel panel_with(double value, double low, double high) {
  Panel p;
  Series axis;
  axis.x = {-1.0, 1.0};
  axis.y = {0.0, 1.0};
  axis.colour = kGrey;
  p.series = {axis};
  Marker m;
  m.kind = Marker::Kind::Interval;
  m.value = value;
  m.low = low;
  m.high = high;
  m.at = 0.5;
  m.colour = {1.0f, 0.0f, 0.0f};
  p.markers = {m};
  return p;
}

}  // namespace

TEST(PlotPng, AnIntervalAcrossZeroIsDrawnAcrossIt) {
  const fs::path png = fs::temp_directory_path() / ("ballistic-plot-" + std::to_string(::getpid()) + ".png");
  // x runs from -1 to 1 over the plot area, padded by 5 %: zero is its middle column.
  write_png({panel_with(0.2, -0.5, 0.6)}, png, 900, 520, 1);
  const std::vector<int> across = red_columns(png);
  ASSERT_FALSE(across.empty());
  const int left = 90, right = 900 - 30;  // the full layout's margins
  const double zero = left + (0 - (-1.1)) / 2.2 * (right - left);
  EXPECT_LT(across.front(), zero - 50);
  EXPECT_GT(across.back(), zero + 50);
  EXPECT_NEAR(across.front(), left + (-0.5 + 1.1) / 2.2 * (right - left), 4);

  // NaN ends: the point alone; a NaN point: nothing.
  write_png({panel_with(0.2, NAN, NAN)}, png, 900, 520, 1);
  const std::vector<int> point = red_columns(png);
  ASSERT_FALSE(point.empty());
  EXPECT_LT(point.back() - point.front(), 14);
  write_png({panel_with(NAN, -0.5, 0.6)}, png, 900, 520, 1);
  EXPECT_TRUE(red_columns(png).empty());
  fs::remove(png);
}
