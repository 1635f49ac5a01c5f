// Plots drawn as PNG images through OpenImageIO, with ticked axes, labels and units; text in the
// DejaVu Sans font. Its definition is in the library ballistic::analysis_png, apart from the
// rest of analysis, so that a program links OpenImageIO (and the libraries it brings) only
// where it draws.
#pragma once

#include <filesystem>
#include <vector>

#include "ballistic/analysis/plot.h"

namespace ballistic::analysis {

// Draws the panels in `columns` columns (row by row: panel i in row i / columns), each
// width / columns px wide and panel_height px high, and writes them, atomically, as a PNG.
// Panels under 500 x 300 px are drawn compact, for small multiples: smaller type, and the first
// panel's legend in a strip above them all. Other legends go below the axes. Markers and points
// that are NaN are not drawn; an interval with a NaN end is drawn as its point alone. Throws
// std::invalid_argument for no panels, columns < 1 or a panel below 200 x 150 pixels,
// std::runtime_error naming the path if it cannot be written.
void write_png(const std::vector<Panel>& panels, const std::filesystem::path& path, int width = 900,
               int panel_height = 520, int columns = 1);

}  // namespace ballistic::analysis
