#pragma once
// Line plots to PNG by driving gnuplot (Debian's gnuplot-nox) as a child process: the data go
// to a temporary file, the script to its standard input.
#include <string>
#include <vector>

namespace scree::render {

struct PlotSeries {
  std::vector<double> x, y;
  std::string label;
};

struct PlotSpec {
  std::string file;  ///< PNG to write
  std::string title, xlabel, ylabel;
  std::vector<PlotSeries> series;
  int width = 900, height = 560;
  bool points = false;  ///< marks at the data points as well as lines
  bool logy = false;
};

/// The gnuplot executable: $SCREE_GNUPLOT if set, else `gnuplot` on PATH; "" if there is none.
std::string find_gnuplot();
/// Draw the plot. Throws scree::Error if gnuplot is missing, fails, or the file is not written.
void plot(const PlotSpec& p);

}  // namespace scree::render
