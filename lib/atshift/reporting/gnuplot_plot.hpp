#pragma once
// PNG plots of CSV columns through gnuplot (Debian's gnuplot-nox, pngcairo terminal), so that
// results come with pictures a user can look at. The PNG is written to a temporary name and
// renamed into place, like every result file.

#include <string>
#include <vector>

namespace atshift {

struct PlotSeries {
  std::string csv;     ///< data file (comma separated, one header line)
  int x_column = 1;    ///< 1-based
  int y_column = 2;    ///< 1-based
  std::string title;
  std::string style = "lines";  ///< gnuplot style: lines, linespoints, points, steps
  std::string y_expression;     ///< instead of y_column: a gnuplot expression such as ($5==1?$3:1/0)
  /// > 0: a heat map's points, x:y coloured by this column on the panel's palette (the style is
  /// then the point's, such as "points pt 5 ps 3").
  int z_column = 0;
};

struct PlotPanel {
  std::string y_label;
  std::vector<PlotSeries> series;
  bool log_y = false;
  std::string z_label{};  ///< the colour bar's label, for panels with heat-map series
  bool log_z = false;
  /// Extra gnuplot commands for this panel (set before its plot command), such as y tics.
  std::string setup{};
};

/// A vertical line across every panel at x (an event such as a synchronisation), labelled in
/// the first panel.
struct PlotMarker {
  double x = 0.0;
  std::string label;
};

struct PlotSpec {
  std::string png;
  std::string title;
  std::string x_label;
  std::vector<PlotPanel> panels;  ///< stacked vertically, sharing the x axis
  std::vector<PlotMarker> x_markers;
  int width = 1000, height_per_panel = 300;
};

/// True when gnuplot is on the PATH.
bool gnuplotAvailable();
/// Renders the plot; returns false (and leaves no file) when gnuplot fails or is missing.
bool renderPlot(const PlotSpec& spec);

}  // namespace atshift
