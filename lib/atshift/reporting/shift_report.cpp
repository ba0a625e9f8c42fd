#include "atshift/reporting/shift_report.hpp"

#include <cstdio>

#include "atshift/io/atomic_file.hpp"
#include "atshift/reporting/gnuplot_plot.hpp"

namespace atshift {
namespace {

struct Column {
  std::string name;
  enum Source { State, Control, Output } source;
  int index;
};

std::vector<Column> trajectoryColumns(const ShiftProblem& problem) {
  const PowertrainDynamics& m = problem.model();
  const Gearbox& box = problem.powertrain().gearbox();
  const OutputLayout& y = m.outputs();
  std::vector<Column> c;
  c.push_back({"w_e", Column::State, 0});
  for (int k = 0; k < m.state().d; ++k) c.push_back({"q_" + box.bodies[m.coordinateBodies()[k]].name, Column::State, 1 + k});
  c.push_back({"x_flex", Column::State, m.state().torsion()});
  c.push_back({"w_w", Column::State, m.state().wheelSpeed()});
  c.push_back({"u_f", Column::Control, 0});
  for (int k = 0; k < m.state().s; ++k) c.push_back({"tau_" + box.elements[m.slipping()[k]].name, Column::Control, 1 + k});
  c.push_back({"w_in", Column::Output, y.bodySpeed(box.input)});
  c.push_back({"w_out", Column::Output, y.bodySpeed(box.output)});
  c.push_back({"T_t", Column::Output, y.turbineTorque()});
  c.push_back({"T_p", Column::Output, y.pumpTorque()});
  c.push_back({"phi", Column::Output, y.speedRatio()});
  c.push_back({"T_engine", Column::Output, y.engineNetTorque()});
  c.push_back({"full_load_margin", Column::Output, y.fullLoadMargin()});
  c.push_back({"T_w", Column::Output, y.wheelTorque()});
  for (int l = 0; l < y.L; ++l) c.push_back({"reaction_" + box.elements[m.locked()[l]].name, Column::Output, y.reactionTorque(l)});
  for (int k = 0; k < y.s; ++k) c.push_back({"slip_" + box.elements[m.slipping()[k]].name, Column::Output, y.slip(k)});
  for (int k = 0; k < y.s; ++k) c.push_back({"P_" + box.elements[m.slipping()[k]].name, Column::Output, y.dissipatedPower(k)});
  c.push_back({"a", Column::Output, y.acceleration()});
  c.push_back({"da_dt", Column::Output, y.jerk()});
  for (int i = 0; i < box.numBodies(); ++i) c.push_back({"w_" + box.bodies[i].name, Column::Output, y.bodySpeed(i)});
  for (int j = 0; j < y.m; ++j) c.push_back({"F_" + box.gearsets[j].name, Column::Output, y.toothForce(j)});
  return c;
}

int columnNumber(const std::vector<Column>& columns, const std::string& name) {
  for (std::size_t i = 0; i < columns.size(); ++i)
    if (columns[i].name == name) return static_cast<int>(i) + 2;  // 1-based, after t
  return -1;
}

}  // namespace

void writeShiftTrajectoryCsv(const std::string& path, const ShiftProblem& problem, const ShiftSolution& solution) {
  const std::vector<Column> columns = trajectoryColumns(problem);
  const SampledTrajectory& tr = solution.trajectory;
  writeFileAtomically(path, [&](std::ostream& out) {
    out << "t";
    for (const Column& c : columns) out << ',' << c.name;
    out << '\n';
    char cell[32];
    for (std::size_t k = 0; k < tr.t.size(); ++k) {
      std::snprintf(cell, sizeof cell, "%.10g", tr.t[k]);
      out << cell;
      for (const Column& c : columns) {
        const double v = c.source == Column::State ? tr.x(c.index, k) : c.source == Column::Control ? tr.u(c.index, k) : tr.y(c.index, k);
        std::snprintf(cell, sizeof cell, ",%.10g", v);
        out << cell;
      }
      out << '\n';
    }
  });
}

void writeShiftLoads(JsonWriter& json, const ShiftProblem& problem, const ShiftLoads& loads) {
  // Every peak with its time, and the limit it is held to (null where the files give none).
  const Powertrain& pt = problem.powertrain();
  const Gearbox& box = pt.gearbox();
  auto peak = [&](const PeakLoad& p, const std::optional<double>& limit) {
    json.beginObject().key("peak").value(p.value).key("time_s").value(p.time).key("limit");
    if (limit) json.value(*limit);
    else json.null();
    json.endObject();
  };
  json.key("loads").beginObject();
  json.key("shaft_torque_Nm");
  peak(loads.shaft_torque, pt.driveline.parameters().shaft_torque_limit);
  json.key("shaft_torque_min_Nm").value(loads.shaft_torque_min).key("shaft_torque_max_Nm").value(loads.shaft_torque_max);
  json.key("element_torque_Nm").beginObject();
  for (int e = 0; e < box.numElements() && e < static_cast<int>(loads.element_torque.size()); ++e) {
    json.key(box.elements[e].name);
    peak(loads.element_torque[e], box.elements[e].capacity);
  }
  json.endObject().key("tooth_force").beginObject();
  for (int j = 0; j < box.numGearsets() && j < static_cast<int>(loads.tooth_force.size()); ++j) {
    json.key(box.gearsets[j].name);
    peak(loads.tooth_force[j], box.gearsets[j].tooth_force_limit);
  }
  json.endObject();
  json.key("tooth_force_unit").beginObject();
  for (const Gearset& set : box.gearsets) json.key(set.name).value(set.given_as_teeth ? "N*m (ring mesh torque)" : "N");
  json.endObject();
  json.key("output_speed_drop_rad_s").value(loads.output_speed_drop).key("output_speed_range_rad_s").value(loads.output_speed_range);
  json.endObject();
}

void writeShiftKeys(JsonWriter& json, const ShiftProblem& problem) {
  json.key("shift").value(problem.label()).key("speed_kmh").value(problem.speedKmh()).key("grade_percent").value(problem.gradePercent());
  json.key("type").value(toString(problem.type())).key("skip").value(problem.shift().skip);
  json.key("pedal");
  if (problem.pedal()) json.value(*problem.pedal());
  else json.null();
}

void writeNamedValues(JsonWriter& json, const char* key, const std::vector<NamedValue>& values) {
  json.key(key).beginObject();
  for (const NamedValue& v : values) json.key(v.name).value(v.value);
  json.endObject();
}

void writeShiftSummary(JsonWriter& json, const ShiftResult& r) {
  const ShiftProblem& problem = *r.problem;
  json.beginObject();
  writeShiftKeys(json, problem);
  json.key("demanded_fuel_mg").value(problem.demandedFuel());
  // The free end: the inertia phase's last node, or with the sync end the settle phase's.
  if (r.end.speed_kmh) json.key("end_speed_kmh").value(*r.end.speed_kmh);
  if (r.end.engine_end) {
    const bool free_engine = *r.end.engine_end == EngineEnd::Free;
    json.key("engine_end").value(free_engine ? "free" : "quasi-steady");
    if (free_engine && r.end.speed_kmh) {
      json.key("end_engine_excess_rad_s");
      if (r.end.engine_excess) json.value(*r.end.engine_excess);
      else json.null();  // no quasi-steady point at the end speed
    }
  }
  json.key("objective").value(toString(r.objective));
  json.key("status").value(r.statusName());
  json.key("solver_status").value(ocp::toString(r.statistics.solver_status)).key("converged").value(r.converged());
  json.key("objective_value").value(r.statistics.objective_value);
  // What min T minimises: the time to the steady point, or to synchronisation with the sync end.
  json.key("shift_duration_s").value(r.timing.duration);
  json.key("end").value(toString(r.end_kind));
  json.key("in_two_stages").value(r.timing.in_two_stages);
  // A skip shift made in stages through an intermediate gear (staged_shift_solver.hpp), or null.
  json.key("stages");
  if (r.timing.inStages()) {
    json.beginObject().key("through_gear").value(r.timing.through_gear);
    json.key("switch_time_s").value(r.timing.stage_switch).endObject();
  } else {
    json.null();
  }
  const ShiftResult::Phase* settle = r.timing.phase("settle");  // the sync end, or a steady end in two stages
  if (settle) json.key("settle_duration_s").value(settle->duration);
  json.key("sync_time_s").value(r.timing.sync).key("settling_time_s");
  // A free engine has not settled when the shift ends: it settles through the converter after it.
  if (r.timing.steady) json.value(*r.timing.steady);
  else json.null();
  json.key("sync_slip_fraction").value(ShiftSolution::kSyncSlipFraction);
  json.key("jerk_integral").value(r.metrics.jerk_integral);
  if (settle) json.key("settle_jerk_integral").value(r.metrics.settle_jerk_integral);
  writeNamedValues(json, "energy_dissipated_J", r.metrics.dissipated_energy);
  json.key("replay").beginObject();
  writeNamedValues(json, "negative_dissipation_J", r.replay.negative_dissipation);
  json.key("worst_negative_fraction").value(r.replay.worst_negative_fraction);
  json.key("node_state_error").value(r.replay.node_state_error);
  if (!r.replay.message.empty()) json.key("message").value(r.replay.message);
  json.endObject();
  writeNamedValues(json, "peak_reaction_torque_Nm", r.metrics.peak_reaction);
  writeShiftLoads(json, problem, r.metrics.loads);
  // The target gear's elements while it settles, the on-coming ones holding (their capacities beside).
  if (settle) writeNamedValues(json, "settle_peak_reaction_torque_Nm", r.metrics.settle_peak_reaction);
  const ShiftResult::Statistics& st = r.statistics;
  json.key("ipopt_iterations").value(st.iterations).key("attempts").value(st.attempts).key("solve_wall_time_s").value(st.wall_time);
  json.key("total_ipopt_iterations").value(st.total_iterations).key("total_solve_wall_time_s").value(st.total_wall_time);
  json.key("total_solve_cpu_time_s").value(st.total_cpu_time);
  json.key("callback_time_s").value(st.callback_time).key("constraint_violation").value(st.constraint_violation);
  json.key("intervals").value(st.intervals).key("substeps").value(st.substeps);
  json.key("substeps_chosen").value(st.substeps_chosen);
  if (!r.message.empty()) json.key("message").value(r.message);
  json.endObject();
}

void writeFrontCsv(const std::string& path, const std::vector<double>& durations, const std::vector<double>& jerk_integrals,
                   const std::vector<std::string>& statuses, int compromise) {
  writeFileAtomically(path, [&](std::ostream& out) {
    out << "point,duration_s,jerk_integral,status,compromise\n";
    for (std::size_t i = 0; i < durations.size(); ++i) {
      char line[160];
      std::snprintf(line, sizeof line, "%zu,%.10g,%.10g,%s,%d\n", i, durations[i], jerk_integrals[i], statuses[i].c_str(),
                    static_cast<int>(i) == compromise ? 1 : 0);
      out << line;
    }
  });
}

void writeFrontCsv(const std::string& path, const ShiftFront& front) {
  std::vector<double> durations, jerks;
  std::vector<std::string> statuses;
  for (const ShiftResult& p : front.points) {
    durations.push_back(p.timing.duration);
    jerks.push_back(p.metrics.jerk_integral);
    statuses.push_back(ocp::toString(p.statistics.solver_status));
  }
  writeFrontCsv(path, durations, jerks, statuses, front.compromise);
}

std::vector<std::string> plotShiftSolutions(const std::string& prefix, const ShiftProblem& problem,
                                            const std::vector<std::string>& csv, const std::vector<std::string>& labels,
                                            const std::vector<PlotMarker>& markers) {
  const std::vector<Column> columns = trajectoryColumns(problem);
  const PowertrainDynamics& m = problem.model();
  const Gearbox& box = problem.powertrain().gearbox();
  auto panel = [&](const std::string& y_label, const std::vector<std::string>& names) {
    PlotPanel p;
    p.y_label = y_label;
    for (std::size_t f = 0; f < csv.size(); ++f)
      for (const std::string& name : names)
        p.series.push_back({csv[f], 1, columnNumber(columns, name), name + (labels[f].empty() ? "" : " (" + labels[f] + ")"),
                            name.rfind("u_", 0) == 0 || name.rfind("tau_", 0) == 0 ? "steps" : "lines", ""});
    return p;
  };
  std::vector<std::string> taus, forces;
  for (int k = 0; k < m.state().s; ++k) taus.push_back("tau_" + box.elements[m.slipping()[k]].name);
  for (const Gearset& set : box.gearsets) forces.push_back("F_" + set.name);
  // The shaft's limit as two horizontal lines (on the first file's time axis).
  auto loadPanel = [&](PlotPanel p, const std::optional<double>& limit) {
    if (limit && !csv.empty())
      for (double sign : {1.0, -1.0})
        p.series.push_back({csv.front(), 1, 0, sign > 0 ? "shaft torque limit" : "", "lines dt 2 lc rgb 'red'",
                            JsonWriter::number(sign * *limit)});
    return p;
  };
  const std::string title = problem.powertrain().name + ", " + problem.label() + " upshift at " +
                            JsonWriter::number(problem.speedKmh()) + " km/h";
  std::vector<std::string> written;
  const std::vector<std::pair<std::string, std::vector<PlotPanel>>> plots{
      {"controls.png", {panel("fuel u_f [mg]", {"u_f"}), panel("element torque [N m]", taus)}},
      {"states.png",
       {panel("speed [rad/s]", {"w_e", "w_in", "w_out"}), panel("shaft torsion [rad]", {"x_flex"}), panel("wheel speed [rad/s]", {"w_w"})}},
      {"torque_acceleration.png",
       {panel("transmission input torque T_t [N m]", {"T_t"}), panel("vehicle a = dw_w/dt [rad/s^2]", {"a"})}},
      {"loads.png", {loadPanel(panel("drive-shaft torque T_w [N m]", {"T_w"}), problem.powertrain().driveline.parameters().shaft_torque_limit),
                     panel("tooth force F [N, or N m with teeth]", forces), panel("output speed w_out [rad/s]", {"w_out"})}}};
  for (const auto& [name, panels] : plots) {
    PlotSpec spec{prefix + name, title, "time [s]", panels, markers};
    if (renderPlot(spec)) written.push_back(spec.png);
  }
  return written;
}

bool plotFront(const std::string& png, const std::string& front_csv, const std::string& title) {
  PlotSpec spec{png, title, "shift duration [s]",
                {{"jerk integral A = int (da/dt)^2 dt",
                  {{front_csv, 2, 3, "min-jerk front", "linespoints", ""},
                   {front_csv, 2, 3, "compromise", "points pt 7 ps 2", "$5==1?$3:1/0"}},
                  true}},
                {}};
  spec.height_per_panel = 450;
  return renderPlot(spec);
}

}  // namespace atshift
