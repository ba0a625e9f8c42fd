#include "atshift/reporting/shift_solution_files.hpp"

#include <cerrno>
#include <cstdio>

#include "atshift/core/input_error.hpp"
#include "atshift/io/atomic_file.hpp"
#include "atshift/io/json_writer.hpp"
#include "atshift/reporting/actuated_shift_report.hpp"
#include "atshift/reporting/shift_report.hpp"

namespace atshift {

void removeStaleFiles(const std::string& dir, const std::vector<std::string>& names) {
  for (const std::string& name : names) {
    const std::string path = dir + "/" + name;
    if (std::remove(path.c_str()) != 0 && errno != ENOENT)
      throw InputError("command line", 0, "--out", "cannot replace '" + path + "'");
  }
}

void writeActuatedSolution(const std::string& dir, const ActuatedShiftProblem& problem, const ActuatedShiftSolution& s,
                           const ActuatedShiftSolveOptions& options, bool plots) {
  // What an earlier run left must not stand beside this one's summary (a stale commands.csv
  // would replay another shift): summary.json first, written last.
  removeStaleFiles(dir, {"summary.json", "trajectory.csv", "last-iterate-trajectory.csv", "commands.csv", "pressures.png",
                         "controls.png", "states.png", "torque_acceleration.png", "loads.png"});
  const std::string trajectory = s.converged() ? "trajectory.csv" : "last-iterate-trajectory.csv";
  const bool have_iterate = !s.phases.empty();
  if (have_iterate) writeActuatedTrajectoryCsv(dir + "/" + trajectory, problem, s);
  if (s.converged()) writeActuatedCommandsCsv(dir + "/commands.csv", problem, s);
  writeFileAtomically(dir + "/summary.json", [&](std::ostream& out) {
    JsonWriter json(out);
    writeActuatedSummary(json, problem, s, options);
  });
  if (s.converged() && plots) plotActuatedShift(dir + "/", problem, dir + "/" + trajectory, s);
}

void writeSolution(const std::string& dir, const std::string& stem, const ShiftProblem& problem, const ShiftSolution& s,
                   const ShiftSolveOptions& options, const std::string& end_definition, bool plots) {
  const std::string trajectory = s.converged() ? "trajectory.csv" : "last-iterate-trajectory.csv";
  writeShiftTrajectoryCsv(dir + "/" + stem + trajectory, problem, s);
  writeFileAtomically(dir + "/" + stem + "summary.json", [&](std::ostream& out) {
    JsonWriter json(out);
    if (end_definition.empty()) {
      writeShiftSummary(json, problem, s, options);
    } else {
      json.beginObject().key("end_definition").value(end_definition).key("solution");
      writeShiftSummary(json, problem, s, options);
      json.endObject();
    }
  });
  if (s.converged() && plots)
    plotShiftSolutions(dir + "/" + stem, problem, {dir + "/" + stem + trajectory}, {""}, {{s.sync_time, "sync"}});
}

}  // namespace atshift
