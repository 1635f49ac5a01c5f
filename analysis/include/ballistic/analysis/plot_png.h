// Plots drawn as PNG images through OpenImageIO, with ticked axes, labels and units; text in the
// DejaVu Sans font. Its definition is in the library ballistic::analysis_png, apart from the
// rest of analysis, so that a program links OpenImageIO (and the libraries it brings) only
// where it draws.
#pragma once

#include <filesystem>
#include <vector>

#include "ballistic/analysis/plot.h"

namespace ballistic::analysis {

// Draws the panels stacked top to bottom and writes them, atomically, as a PNG. Throws
// std::invalid_argument for no panels or a size below 200 x 150 pixels, std::runtime_error
// naming the path if it cannot be written.
void write_png(const std::vector<Panel>& panels, const std::filesystem::path& path, int width = 900,
               int panel_height = 520);

}  // namespace ballistic::analysis
