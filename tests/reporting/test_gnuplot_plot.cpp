// renderPlot (lib/atshift/reporting/gnuplot_plot.hpp) without gnuplot: a stand-in `gnuplot` first
// on the PATH keeps the script it is given and writes the PNG the script names, so the test reads
// the exact gnuplot text of a plot (terminal size, stacked panels, quoted titles, columns and
// expressions, heat-map series, log scales, event markers) and sees that the PNG is renamed into
// place, and that a failing gnuplot leaves neither a PNG nor a temporary file.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "atshift/reporting/gnuplot_plot.hpp"
#include "support/temporary_directory.hpp"

namespace atshift {
namespace {

namespace fs = std::filesystem;

class GnuplotScript : public ::testing::Test {
 protected:
  void SetUp() override {
    fs::create_directory(directory_ / "bin");
    // The stand-in: keeps the script, writes the file of its `set output` line, and exits with
    // $FAKE_GNUPLOT_STATUS.
    const fs::path gnuplot = directory_ / "bin" / "gnuplot";
    std::ofstream(gnuplot) << "#!/bin/sh\ncp \"$1\" \"$(dirname \"$0\")/script.gp\"\n"
                              "out=$(sed -n \"s/^set output '\\(.*\\)'$/\\1/p\" \"$1\")\n"
                              "printf 'PNG' > \"$out\"\nexit \"${FAKE_GNUPLOT_STATUS:-0}\"\n";
    fs::permissions(gnuplot, fs::perms::owner_all);
    const char* path = std::getenv("PATH");
    saved_path_ = path != nullptr ? path : "";
    ::setenv("PATH", ((directory_ / "bin").string() + ":" + saved_path_).c_str(), 1);
  }
  void TearDown() override {
    ::setenv("PATH", saved_path_.c_str(), 1);
    ::unsetenv("FAKE_GNUPLOT_STATUS");
  }

  PlotSpec twoPanels() const {
    PlotSpec spec;
    spec.png = (directory_ / "shift.png").string();
    spec.title = "Driver's 1-2";
    spec.x_label = "t [s]";
    spec.width = 800;
    PlotPanel controls;
    controls.y_label = "torque [N m]";
    controls.series = {{"a.csv", 1, 3, "u_f", "steps", "", 0}, {"a.csv", 1, 0, "locked", "lines", "($5==1?$3:1/0)", 0}};
    PlotPanel heat;
    heat.y_label = "speed [km/h]";
    heat.log_y = true;
    heat.z_label = "jerk";
    heat.series = {{"map.csv", 2, 3, "cells", "points pt 5 ps 3", "", 4}};
    spec.panels = {controls, heat};
    spec.x_markers = {{0.25, "sync"}};
    return spec;
  }
  std::vector<std::string> scriptLines() const {
    std::ifstream in(directory_ / "bin" / "script.gp");
    std::vector<std::string> lines;
    for (std::string line; std::getline(in, line);) lines.push_back(line);
    return lines;
  }
  std::vector<std::string> filesBesideThePng() const {
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(directory_))
      if (entry.path().filename() != "bin") names.push_back(entry.path().filename().string());
    return names;
  }

  const testing::TemporaryDirectory temporary_{"gnuplot"};
  const fs::path& directory_ = temporary_.path();
  std::string saved_path_;
};

TEST_F(GnuplotScript, StacksThePanelsWithTheirSeriesMarkersAndScales) {
  const PlotSpec spec = twoPanels();
  ASSERT_TRUE(renderPlot(spec));
  const std::string temporary = spec.png + ".partial-" + std::to_string(::getpid()) + ".png";
  const std::vector<std::string> expected = {
      "set terminal pngcairo size 800,660 font 'sans,10'",  // 2 panels of 300 and a 60 title
      "set output '" + temporary + "'",
      "set datafile separator ','",
      "set multiplot layout 2,1 title 'Driver''s 1-2'",
      "set arrow 1 from 0.25, graph 0 to 0.25, graph 1 nohead dt 2 lw 1.5 lc rgb 'gray30'",
      "set label 1 'sync' at 0.25, graph 0.95 offset 0.5,0 front",
      "set ylabel 'torque [N m]'",
      "unset logscale y",
      "set xlabel ''",
      "plot 'a.csv' every ::1 using 1:3 with steps lw 2 title 'u_f', "
      "'a.csv' every ::1 using 1:(($5==1?$3:1/0)) with lines lw 2 title 'locked'",
      "unset label 1",
      "set ylabel 'speed [km/h]'",
      "set logscale y",
      "set cblabel 'jerk'",
      "set xlabel 't [s]'",
      "plot 'map.csv' every ::1 using 2:3:4 with points pt 5 ps 3 lc palette title 'cells'",
      "unset multiplot",
  };
  const std::vector<std::string> lines = scriptLines();
  std::size_t at = 0;
  for (const std::string& line : expected) {
    while (at < lines.size() && lines[at] != line) ++at;
    ASSERT_LT(at, lines.size()) << "missing, or out of order: " << line;
  }
  EXPECT_EQ(lines.back(), "unset multiplot");
  EXPECT_EQ(filesBesideThePng(), std::vector<std::string>{"shift.png"}) << "renamed into place, the script removed";
}

TEST_F(GnuplotScript, AFailingGnuplotLeavesNoPngAndNoTemporaryFile) {
  ::setenv("FAKE_GNUPLOT_STATUS", "1", 1);
  EXPECT_FALSE(renderPlot(twoPanels()));
  EXPECT_TRUE(filesBesideThePng().empty());
}

TEST_F(GnuplotScript, APlotWithoutPanelsIsNotRendered) {
  PlotSpec spec = twoPanels();
  spec.panels.clear();
  EXPECT_FALSE(renderPlot(spec));
  EXPECT_FALSE(fs::exists(directory_ / "bin" / "script.gp"));
}

}  // namespace
}  // namespace atshift
