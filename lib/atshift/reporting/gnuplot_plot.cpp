#include "atshift/reporting/gnuplot_plot.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>

namespace atshift {
namespace {
std::string quoted(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}
}  // namespace

bool gnuplotAvailable() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

bool renderPlot(const PlotSpec& spec) {
  if (spec.panels.empty() || !gnuplotAvailable()) return false;
  const std::string temporary = spec.png + ".partial-" + std::to_string(::getpid()) + ".png";
  const std::string script_path = spec.png + ".partial-" + std::to_string(::getpid()) + ".gp";
  {
    std::ofstream gp(script_path);
    const int height = spec.height_per_panel * static_cast<int>(spec.panels.size()) + 60;
    gp << "set terminal pngcairo size " << spec.width << "," << height << " font 'sans,10'\n";
    gp << "set output " << quoted(temporary) << "\n";
    // Fixed margins so that the panels share one x scale on the page (markers line up).
    gp << "set datafile separator ','\nset grid\nset key outside right\nset lmargin 12\nset rmargin 22\n";
    gp << "set multiplot layout " << spec.panels.size() << ",1 title " << quoted(spec.title) << "\n";
    for (std::size_t m = 0; m < spec.x_markers.size(); ++m) {
      gp << "set arrow " << m + 1 << " from " << spec.x_markers[m].x << ", graph 0 to " << spec.x_markers[m].x
         << ", graph 1 nohead dt 2 lw 1.5 lc rgb 'gray30'\n";
    }
    for (std::size_t p = 0; p < spec.panels.size(); ++p) {
      const PlotPanel& panel = spec.panels[p];
      for (std::size_t m = 0; m < spec.x_markers.size(); ++m) {
        if (p == 0)
          gp << "set label " << m + 1 << " " << quoted(spec.x_markers[m].label) << " at " << spec.x_markers[m].x
             << ", graph 0.95 offset 0.5,0 front\n";
        else
          gp << "unset label " << m + 1 << "\n";
      }
      gp << "set ylabel " << quoted(panel.y_label) << "\n";
      gp << (panel.log_y ? "set logscale y\n" : "unset logscale y\n");
      gp << (panel.log_z ? "set logscale cb\n" : "unset logscale cb\n");
      gp << "set cblabel " << quoted(panel.z_label) << "\n" << panel.setup << (panel.setup.empty() ? "" : "\n");
      gp << "set xlabel " << quoted(p + 1 == spec.panels.size() ? spec.x_label : "") << "\n";
      gp << "plot ";
      for (std::size_t s = 0; s < panel.series.size(); ++s) {
        const PlotSeries& series = panel.series[s];
        const std::string y = series.y_expression.empty() ? std::to_string(series.y_column) : "(" + series.y_expression + ")";
        gp << (s ? ", " : "") << quoted(series.csv) << " every ::1 using " << series.x_column << ":" << y;
        if (series.z_column > 0)
          gp << ":" << series.z_column << " with " << series.style << " lc palette title " << quoted(series.title);
        else
          gp << " with " << series.style << " lw 2 title " << quoted(series.title);
      }
      gp << "\n";
    }
    gp << "unset multiplot\n";
  }
  const std::string command = "gnuplot " + quoted(script_path) + " >/dev/null 2>&1";
  const bool ok = std::system(command.c_str()) == 0;
  std::remove(script_path.c_str());
  if (!ok) {
    std::remove(temporary.c_str());
    return false;
  }
  return std::rename(temporary.c_str(), spec.png.c_str()) == 0;
}

}  // namespace atshift
