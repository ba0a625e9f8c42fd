#pragma once
// The shift map's command (apps/command_map.cpp) as a function, for `atshift map` and for its
// presets: `atshift sweep` is a map with every cell solved from nothing on a level road
// (apps/command_sweep.cpp).

#include <string>

namespace atshift::cli {

/// `atshift map`'s options, with its defaults.
struct MapCommandOptions {
  std::string powertrain, shifts = "up", speeds = "5", pedals = "road", grades = "0", objectives = "min-time,zero-jerk";
  std::string out, end = "steady", stages = "auto";
  int jobs = 0, intervals = 50, max_iterations = 3000;
  double time_budget = 120.0;
  bool resume = false, cold = false, no_plots = false;
  bool no_load_limits = false;  ///< --no-load-limits: the files' load limits dropped
};

/// Builds the grid, solves its chains (worker processes, or the ranks under mpirun), writes DIR
/// and returns the exit status (command_map.cpp's header).
int runMap(const MapCommandOptions& options);

}  // namespace atshift::cli
