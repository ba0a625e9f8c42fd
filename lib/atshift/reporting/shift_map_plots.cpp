#include "atshift/reporting/shift_map_plots.hpp"

#include <sys/stat.h>

#include <cctype>
#include <cstdlib>
#include <map>
#include <set>
#include <sstream>

#include "atshift/io/atomic_file.hpp"
#include "atshift/io/json_writer.hpp"
#include "atshift/reporting/gnuplot_plot.hpp"

namespace atshift {
namespace {

/// Where road load sits on a speed × pedal map: below pedal 0, labelled.
constexpr double kRoadLoadRow = -0.15;

std::string fileSafe(std::string text) {
  for (char& c : text)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '.')) c = '_';
  return text;
}

std::string html(const std::string& text) {
  std::string out;
  for (char c : text) out += c == '<' ? "&lt;" : c == '>' ? "&gt;" : c == '&' ? "&amp;" : std::string(1, c);
  return out;
}

}  // namespace

std::vector<std::string> writeShiftMapPlots(const std::vector<MapPlotCell>& cells, const std::string& dir) {
  std::vector<std::string> written;
  if (cells.empty() || !gnuplotAvailable()) return written;
  const std::string plots = dir + "/plots";
  ::mkdir(plots.c_str(), 0755);
  std::set<double> grades;
  std::set<std::string> demands;
  for (const MapPlotCell& c : cells) {
    grades.insert(c.grade_percent);
    demands.insert(c.demand);
  }
  const bool by_grade = grades.size() > 1 || demands.size() == 1;
  // One picture per shift, objective and (speed × grade) demand; in the map's order.
  std::vector<std::string> order;
  std::map<std::string, std::vector<const MapPlotCell*>> groups;
  std::map<std::string, std::string> titles;
  for (const MapPlotCell& c : cells) {
    if (!c.objective) continue;
    const std::string objective = toString(*c.objective);
    const std::string key = c.shift + (by_grade ? "-pedal-" + c.demand : "") + "-" + objective;
    if (!groups.count(key)) {
      order.push_back(key);
      titles[key] = c.shift + (by_grade ? (c.demand == "road" ? ", road load" : ", pedal " + c.demand) : "") + ", " +
                    objective;
    }
    groups[key].push_back(&c);
  }
  std::ostringstream index;
  index << "<!doctype html>\n<html><head><meta charset=\"utf-8\"><title>atshift map</title>\n"
        << "<style>body{font-family:sans-serif} img{max-width:100%;border:1px solid #ccc}</style></head><body>\n"
        << "<h1>Shift map</h1>\n<p>Per picture: duration, jerk integral, dissipated energy and peak drive-shaft torque over vehicle speed and "
        << (by_grade ? "road grade" : "pedal (road load below pedal 0)") << "; &times; marks a cell that did not solve. "
        << "The numbers are in <a href=\"../map.csv\">map.csv</a>.</p>\n";
  for (const std::string& key : order) {
    const std::string name = fileSafe(key);
    const std::string solved_csv = plots + "/" + name + ".csv", failed_csv = plots + "/" + name + "-failed.csv";
    std::ostringstream solved, failed;
    solved << "speed_kmh,y,duration_s,jerk_integral,energy_J,peak_shaft_torque_Nm\n";
    failed << "speed_kmh,y\n";
    for (const MapPlotCell* c : groups[key]) {
      const double y = by_grade ? c->grade_percent : c->demand == "road" ? kRoadLoadRow : std::atof(c->demand.c_str());
      if (c->solved())
        solved << JsonWriter::number(c->speed_kmh) << ',' << JsonWriter::number(y) << ',' << JsonWriter::number(c->duration)
               << ',' << JsonWriter::number(c->jerk_integral) << ',' << JsonWriter::number(c->energy) << ','
               << JsonWriter::number(c->peak_shaft_torque) << '\n';
      else
        failed << JsonWriter::number(c->speed_kmh) << ',' << JsonWriter::number(y) << '\n';
    }
    writeFileAtomically(solved_csv, solved.str());
    writeFileAtomically(failed_csv, failed.str());
    PlotSpec spec;
    spec.png = plots + "/" + name + ".png";
    spec.title = titles[key];
    spec.x_label = "vehicle speed [km/h]";
    spec.width = 900;
    spec.height_per_panel = 260;
    const std::string y_label = by_grade ? "grade [%]" : "pedal";
    const std::string setup = by_grade ? "set offsets 0.5, 0.5, 0.5, 0.5" : "set offsets 0.5, 0.5, 0.1, 0.1\nset ytics add ('road' " +
                                                                              JsonWriter::number(kRoadLoadRow) + ")";
    const struct {
      const char* label;
      int column;
      bool log;
    } quantities[] = {{"duration [s]", 3, false}, {"jerk integral [m^2/s^5]", 4, true}, {"energy dissipated [J]", 5, false},
                      {"peak drive-shaft torque |T_w| [N m]", 6, false}};
    for (const auto& q : quantities) {
      PlotPanel panel;
      panel.y_label = y_label;
      panel.z_label = q.label;
      panel.log_z = q.log;
      panel.setup = setup;
      PlotSeries cells_series{solved_csv, 1, 2, "", "points pt 5 ps 3", "", q.column};
      PlotSeries failed_series{failed_csv, 1, 2, "not solved", "points pt 2 ps 2 lc rgb 'black'", "", 0};
      panel.series = {cells_series, failed_series};
      spec.panels.push_back(panel);
    }
    if (!renderPlot(spec)) continue;
    written.push_back(name + ".png");
    index << "<h2>" << html(titles[key]) << "</h2>\n<img src=\"" << name << ".png\" alt=\"" << html(titles[key]) << "\">\n";
  }
  index << "</body></html>\n";
  if (!written.empty()) writeFileAtomically(plots + "/index.html", index.str());
  return written;
}

}  // namespace atshift
