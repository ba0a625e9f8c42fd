#include "atshift/reporting/shift_solution_files.hpp"

#include <cerrno>
#include <cstdio>
#include <stdexcept>

#include "atshift/core/input_error.hpp"
#include "atshift/io/atomic_file.hpp"
#include "atshift/io/json_writer.hpp"
#include "atshift/reporting/actuated_shift_report.hpp"
#include "atshift/reporting/shift_report.hpp"

namespace atshift {
namespace {

const char* trajectoryName(const ShiftResult& r) { return r.converged() ? "trajectory.csv" : "last-iterate-trajectory.csv"; }

void writeUnderPressureControl(const std::string& dir, const ShiftResult& r, bool plots) {
  const ActuatedShiftProblem& problem = *r.pressure_problem;
  const ActuatedShiftSolution& s = *r.pressure;
  // What an earlier run left must not stand beside this one's summary (a stale commands.csv
  // would replay another shift): summary.json first, written last.
  removeStaleFiles(dir, {"summary.json", "trajectory.csv", "last-iterate-trajectory.csv", "commands.csv", "pressures.png",
                         "controls.png", "states.png", "torque_acceleration.png", "loads.png"});
  const std::string trajectory = trajectoryName(r);
  if (!s.phases.empty()) writeActuatedTrajectoryCsv(dir + "/" + trajectory, problem, s);
  if (r.converged()) writeActuatedCommandsCsv(dir + "/commands.csv", problem, s);
  writeFileAtomically(dir + "/summary.json", [&](std::ostream& out) {
    JsonWriter json(out);
    writeActuatedSummary(json, r);
  });
  if (r.converged() && plots) plotActuatedShift(dir + "/", problem, dir + "/" + trajectory, s);
}

void writeUnderTorqueControl(const std::string& dir, const ShiftResult& r, bool plots) {
  const std::string trajectory = trajectoryName(r);
  writeShiftTrajectoryCsv(dir + "/" + trajectory, *r.problem, *r.torque);
  writeFileAtomically(dir + "/summary.json", [&](std::ostream& out) {
    JsonWriter json(out);
    if (r.end_definition.empty()) {
      writeShiftSummary(json, r);
    } else {
      json.beginObject().key("end_definition").value(r.end_definition).key("solution");
      writeShiftSummary(json, r);
      json.endObject();
    }
  });
  if (r.converged() && plots) plotShiftSolutions(dir + "/", *r.problem, {dir + "/" + trajectory}, {""}, {{r.timing.sync, "sync"}});
}

void writeFrontUnderPressureControl(const std::string& dir, const ShiftFront& front, bool plots) {
  const ActuatedShiftProblem& problem = *front.pressure_problem;
  const ShiftProblem& shift = problem.shiftProblem();
  // What an earlier front left under these names must not stand beside this one's summary.
  std::vector<std::string> stale{"summary.json", "front.csv", "front.png"};
  for (int i = 0; i < 100; ++i)
    for (const char* name : {"trajectory.csv", "last-iterate-trajectory.csv", "commands.csv", "pressures.png", "controls.png",
                             "states.png"})
      stale.push_back("point-" + std::to_string(i) + "-" + name);
  removeStaleFiles(dir, stale);
  for (std::size_t i = 0; i < front.points.size(); ++i) {
    const ShiftResult& r = front.points[i];
    const std::string stem = dir + "/point-" + std::to_string(i) + "-";
    writeActuatedTrajectoryCsv(stem + trajectoryName(r), problem, *r.pressure);
    if (r.converged()) writeActuatedCommandsCsv(stem + "commands.csv", problem, *r.pressure);
  }
  if (front.complete) writeFrontCsv(dir + "/front.csv", front);
  if (front.complete && plots) {
    plotFront(dir + "/front.png", dir + "/front.csv",
              shift.powertrain().name + ", " + shift.label() + " under pressure control: time/jerk trade-off");
    const std::string knee = dir + "/point-" + std::to_string(front.compromise) + "-";
    plotActuatedShift(knee, problem, knee + "trajectory.csv", *front.points[static_cast<std::size_t>(front.compromise)].pressure);
  }
  writeFileAtomically(dir + "/summary.json", [&](std::ostream& out) {
    JsonWriter json(out);
    json.beginObject().key("shift").value(shift.label()).key("speed_kmh").value(shift.speedKmh()).key("actuators").value("pressure");
    json.key("complete").value(front.complete).key("end_definition").value(front.end_definition);
    json.key("compromise").value(front.compromise).key("points").beginArray();
    for (const ShiftResult& r : front.points) writeActuatedSummary(json, r);
    json.endArray().endObject();
  });
}

void writeFrontUnderTorqueControl(const std::string& dir, const ShiftFront& front, bool plots) {
  const ShiftProblem& problem = *front.problem;
  // min T, the compromise and min A are plotted together.
  auto label = [&](std::size_t i) -> const char* {
    if (i == 0) return "min T";
    if (i + 1 == front.points.size()) return "min A";
    return static_cast<int>(i) == front.compromise ? "compromise" : nullptr;
  };
  std::vector<std::string> csv, labels;
  std::vector<PlotMarker> markers;
  for (std::size_t i = 0; i < front.points.size(); ++i) {
    const ShiftResult& r = front.points[i];
    const std::string path = dir + "/point-" + std::to_string(i) + "-" + trajectoryName(r);
    writeShiftTrajectoryCsv(path, problem, *r.torque);
    if (!r.converged() || !label(i)) continue;
    csv.push_back(path);
    labels.push_back(label(i));
    markers.push_back({r.timing.sync, std::string("sync ") + label(i)});
  }
  if (front.complete) writeFrontCsv(dir + "/front.csv", front);
  if (front.complete && plots) {
    plotFront(dir + "/front.png", dir + "/front.csv", problem.powertrain().name + ", " + problem.label() + ": time/jerk trade-off");
    plotShiftSolutions(dir + "/", problem, csv, labels, markers);
  }
  writeFileAtomically(dir + "/summary.json", [&](std::ostream& out) {
    JsonWriter json(out);
    json.beginObject().key("shift").value(problem.label()).key("speed_kmh").value(problem.speedKmh());
    json.key("complete").value(front.complete).key("end_definition").value(front.end_definition);
    json.key("compromise").value(front.compromise).key("points").beginArray();
    for (const ShiftResult& r : front.points) writeShiftSummary(json, r);
    json.endArray().key("min_time");
    writeShiftSummary(json, *front.min_time);
    json.endObject();
  });
}

}  // namespace

void removeStaleFiles(const std::string& dir, const std::vector<std::string>& names) {
  for (const std::string& name : names) {
    const std::string path = dir + "/" + name;
    if (std::remove(path.c_str()) != 0 && errno != ENOENT)
      throw InputError("command line", 0, "--out", "cannot replace '" + path + "'");
  }
}

void writeShiftResult(const std::string& dir, const ShiftResult& result, bool plots) {
  // A result carries its control's solution (torqueResult, pressureResult); a hand-made one may not.
  if (!result.problem || (result.control == ShiftControl::Pressure ? !result.pressure || !result.pressure_problem : !result.torque))
    throw std::invalid_argument("writeShiftResult: the result carries no solution of its control (make it by torqueResult or pressureResult)");
  if (result.control == ShiftControl::Pressure) writeUnderPressureControl(dir, result, plots);
  else writeUnderTorqueControl(dir, result, plots);
}

void writeShiftFront(const std::string& dir, const ShiftFront& front, bool plots) {
  const bool pressure = front.control == ShiftControl::Pressure;
  bool whole = front.problem && (pressure ? front.pressure_problem != nullptr : front.min_time.has_value());
  for (const ShiftResult& r : front.points) whole = whole && (pressure ? r.pressure.has_value() : r.torque.has_value());
  if (!whole) throw std::invalid_argument("writeShiftFront: the front lacks its problem, min T or a point's solution (make it by solveFront)");
  if (front.control == ShiftControl::Pressure) writeFrontUnderPressureControl(dir, front, plots);
  else writeFrontUnderTorqueControl(dir, front, plots);
}

}  // namespace atshift
