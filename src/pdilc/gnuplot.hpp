#pragma once
// Figures through gnuplot (Debian package gnuplot-nox), driven by its command stream: data go
// to a temporary file, the script to gnuplot's stdin, and the picture is renamed into place only
// when gnuplot exits cleanly. No hand-written rendering.
#include <string>
#include <vector>

namespace pdilc {

struct PlotSeries {
  std::vector<double> x, y;   // finite values only (checked)
  std::string title;          // legend entry
  std::string style = "lines lw 2";
};

struct PlotSpec {
  std::string title, xlabel, ylabel;
  std::vector<PlotSeries> series;
  bool logy = false;
  bool equal_axes = false;     // same scale on x and y (XY paths)
  int width = 900, height = 560;
  std::string extra;           // further gnuplot commands (set key ..., etc.)
};

// Writes `path` (.png via pngcairo, or .svg). Throws pdilc::Error naming the path if gnuplot is
// missing or fails, or if a value is not finite.
void plot_to_file(const PlotSpec& spec, const std::string& path);

// Several plots stacked in one picture (multiplot), e.g. axis errors of x above y.
void plot_stack_to_file(const std::vector<PlotSpec>& panels, const std::string& path, int width = 900,
                        int height_per_panel = 320);

bool gnuplot_available();

}  // namespace pdilc
