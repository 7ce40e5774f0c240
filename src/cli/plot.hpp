// `skymbd plot RESULT.csv --y COLS [--x COL] -o fig.png|.svg`: line plots of a result's columns,
// drawn by gnuplot (pngcairo or svg terminal), axis labels with units from the column names.
#pragma once

#include <string>
#include <vector>

namespace skymbd::cli {

struct PlotArgs {
  std::string csv;
  std::string out;             ///< .png or .svg
  std::vector<std::string> y;  ///< columns on the vertical axis (one curve each)
  std::string x = "t";         ///< column on the horizontal axis
  std::string title;           ///< empty: the file name
  int width = 800, height = 500;  ///< pixels (PNG) or points (SVG)
};

/// Returns the exit code; throws std::invalid_argument for bad input (a missing column, an
/// unreadable CSV, an unwritable output) and std::runtime_error when gnuplot fails.
int cmdPlot(const PlotArgs& a);

}  // namespace skymbd::cli
