#include "atshift/reporting/actuated_shift_report.hpp"

#include <algorithm>
#include <cstdio>

#include "atshift/io/atomic_file.hpp"
#include "atshift/optimization/shift_optimizer.hpp"
#include "atshift/reporting/gnuplot_plot.hpp"
#include "atshift/reporting/shift_report.hpp"

namespace atshift {
namespace {

/// One node of the solution in the quantities of trajectory.csv.
struct NodeValues {
  double u_f = 0.0, w_e = 0.0, w_t = 0.0, w_w = 0.0, T_t = 0.0, a = 0.0, jerk = 0.0;
  std::vector<double> command, pressure, capacity, torque, slip;  // per channel
};

NodeValues nodeValues(const ActuatedShiftProblem& problem, int p, const ocp::GridTrajectory& g, int k,
                      ActuatedPowertrainDynamicsData& data) {
  const ActuatedPowertrainDynamics& m = problem.phaseModel(p);
  const ActuatedLayout& L = m.layout();
  const OutputLayout& y = m.base().outputs();
  const int N = static_cast<int>(g.U.cols());
  const auto u = g.U.col(std::min(k, N - 1));  // the last node takes the last interval's controls
  m.calc(data, g.X.col(k), u, TableBounds::Extend);
  const Eigen::VectorXd& v = data.values;
  NodeValues n;
  n.u_f = u[ActuatedLayout::fuel()];
  n.w_e = g.X(StateLayout::engineSpeed(), k);
  n.w_t = g.X(m.base().state().turbineSpeed(), k);
  n.w_w = g.X(m.base().state().wheelSpeed(), k);
  n.T_t = v[L.baseOutput(y.turbineTorque())];
  n.a = v[L.baseOutput(y.acceleration())];
  n.jerk = v[L.baseOutput(y.jerk())];
  const Gearbox& box = problem.shiftProblem().powertrain().gearbox();
  const Eigen::VectorXd speeds = v.segment(L.baseOutput(y.bodySpeed(0)), y.n);
  for (int c = 0; c < L.m; ++c) {
    const ActuatedChannel& channel = m.channels()[static_cast<std::size_t>(c)];
    n.command.push_back(u[L.command(c)]);
    n.pressure.push_back(g.X(L.pressure(c), k));
    n.slip.push_back(box.elements[channel.element].slip(speeds));
    switch (channel.role) {
      case ActuatedRole::Slipping:
        n.torque.push_back(v[L.channelOutput(c, 0)]);
        n.capacity.push_back(v[L.channelOutput(c, 1)]);
        break;
      case ActuatedRole::Holding: {  // margins C − rho and C + rho
        const double below = v[L.channelOutput(c, 0)], above = v[L.channelOutput(c, 1)];
        n.torque.push_back(0.5 * (above - below));
        n.capacity.push_back(0.5 * (above + below));
        break;
      }
      case ActuatedRole::Open:  // filling: the plates do not touch
        n.torque.push_back(0.0);
        n.capacity.push_back(0.0);
        break;
    }
  }
  return n;
}

std::vector<std::string> elementNames(const ActuatedShiftProblem& problem) {
  const Gearbox& box = problem.shiftProblem().powertrain().gearbox();
  std::vector<std::string> names;
  for (int e : problem.elements()) names.push_back(box.elements[e].name);
  return names;
}

std::vector<std::string> trajectoryHeader(const ActuatedShiftProblem& problem) {
  std::vector<std::string> h{"t", "phase", "u_f", "w_e", "w_t", "w_w", "T_t", "a", "da_dt"};
  for (const std::string& e : elementNames(problem))
    for (const char* q : {"p_cmd_", "p_", "C_", "tau_", "slip_"}) h.push_back(q + e);
  return h;
}

int columnOf(const std::vector<std::string>& header, const std::string& name) {
  return static_cast<int>(std::find(header.begin(), header.end(), name) - header.begin()) + 1;  // 1-based
}

}  // namespace

void writeActuatedTrajectoryCsv(const std::string& path, const ActuatedShiftProblem& problem,
                                const ActuatedShiftSolution& solution) {
  const std::vector<std::string> header = trajectoryHeader(problem);
  writeFileAtomically(path, [&](std::ostream& out) {
    for (std::size_t i = 0; i < header.size(); ++i) out << (i ? "," : "") << header[i];
    out << '\n';
    char cell[32];
    const auto put = [&](double value) {
      std::snprintf(cell, sizeof cell, ",%.10g", value);
      out << cell;
    };
    for (int p = 0; p < static_cast<int>(solution.phases.size()); ++p) {
      const ocp::GridTrajectory& g = solution.phases[static_cast<std::size_t>(p)];
      ActuatedPowertrainDynamicsData data = problem.phaseModel(p).createData();
      const int N = static_cast<int>(g.U.cols());
      for (int k = 0; k <= N; ++k) {
        const NodeValues n = nodeValues(problem, p, g, k, data);
        std::snprintf(cell, sizeof cell, "%.10g", solution.phase_start[static_cast<std::size_t>(p)] + g.t_final * k / N);
        out << cell << ',' << p;
        for (double value : {n.u_f, n.w_e, n.w_t, n.w_w, n.T_t, n.a, n.jerk}) put(value);
        for (std::size_t c = 0; c < n.command.size(); ++c)
          for (double value : {n.command[c], n.pressure[c], n.capacity[c], n.torque[c], n.slip[c]}) put(value);
        out << '\n';
      }
    }
  });
}

void writeActuatedCommandsCsv(const std::string& path, const ActuatedShiftProblem& problem,
                              const ActuatedShiftSolution& solution) {
  // The replay's own history (clamped to the commands' ranges), each held row written twice: at
  // its start and kJumpTime before the next, so that the CSV's linear interpolation holds it.
  const ControlHistory history = actuatedCommandHistory(problem, solution);
  writeFileAtomically(path, [&](std::ostream& out) {
    out << "# the optimal fuel [mg] and pressure commands [bar] of " << problem.shiftProblem().label()
        << ", held over each interval (each jump " << kJumpTime << " s long)\nt,u_f";
    for (const std::string& e : elementNames(problem)) out << ',' << e << "_pressure";
    out << '\n';
    char cell[32];
    const auto row = [&](double t, int r) {
      std::snprintf(cell, sizeof cell, "%.12g", t);
      out << cell;
      for (int c = 0; c < history.columns(); ++c) {
        std::snprintf(cell, sizeof cell, ",%.12g", history.values(r, c));
        out << cell;
      }
      out << '\n';
    };
    const int rows = static_cast<int>(history.times.size());
    for (int r = 0; r + 1 < rows; ++r) {
      row(history.times[static_cast<std::size_t>(r)], r);
      row(history.times[static_cast<std::size_t>(r) + 1] - kJumpTime, r);
    }
    row(history.times.back(), rows - 1);
  });
}

void writeActuatedSummary(JsonWriter& json, const ShiftResult& r) {
  const ShiftProblem& shift = *r.problem;
  json.beginObject();
  writeShiftKeys(json, shift);
  json.key("actuators").value("pressure").key("objective").value(toString(r.objective));
  // A converged solve whose end does not hold (ActuatedEndCheck) is not an optimum of the shift.
  json.key("status").value(r.statusName());
  json.key("solver_status").value(ocp::toString(r.statistics.solver_status));
  json.key("converged").value(r.converged()).key("end_holds").value(r.optimal());
  json.key("shift_duration_s").value(r.timing.duration);
  json.key("torque_controlled_min_time_s").value(r.timing.torque_controlled_min_time);
  json.key("phases").beginArray();
  for (const ShiftResult::Phase& p : r.timing.phases)
    json.beginObject()
        .key("name").value(p.name)
        .key("start_s").value(p.start)
        .key("duration_s").value(p.duration)
        .key("intervals").value(p.intervals)
        .key("substeps").value(p.substeps)
        .endObject();
  json.endArray();
  json.key("fill_time_s").value(r.timing.fill);
  json.key("breakaway_time_s").value(r.timing.breakaway);
  const ShiftResult::Replay& replay = r.replay;
  json.key("sync_time_s").value(r.timing.sync).key("sync_slip_fraction").value(ShiftSolution::kSyncSlipFraction);
  json.key("jerk_integral").value(r.metrics.jerk_integral).key("objective_value").value(r.statistics.objective_value);
  json.key("replay").beginObject().key("jerk_integral").value(replay.jerk_integral);
  writeNamedValues(json, "energy_dissipated_J", r.metrics.dissipated_energy);
  json.key("breakaway_time_s").value(replay.breakaway).key("lock_time_s").value(replay.lock);
  json.key("stick_slip_events").value(replay.events).key("node_state_error").value(replay.node_state_error);
  json.key("energy_residual").value(replay.energy_residual);
  writeNamedValues(json, "negative_dissipation_J", replay.negative_dissipation);
  if (!replay.message.empty()) json.key("message").value(replay.message);
  json.endObject();
  // The end as physics (ActuatedEndCheck): at t_f on the solution and the replay, then the replay's
  // settle window in the target gear.
  const ActuatedEndCheck end = replay.end_check.value_or(ActuatedEndCheck{});
  json.key("end").beginObject().key("holds").value(end.holds).key("settle_window_s").value(end.settle_window);
  json.key("window_stick_slip_events").value(end.window_events);
  json.key("elements").beginObject();
  for (const ActuatedEndCheck::Element& e : end.elements) {
    json.key(e.name).beginObject().key("role").value(e.on_coming ? "on-coming" : "off-going");
    json.key("pressure_bar").value(e.pressure).key("torque_Nm").value(e.torque).key("static_capacity_Nm").value(e.capacity);
    if (e.on_coming) json.key("holding_margin").value(e.margin());
    else json.key("released_torque_Nm").value(e.released_torque);
    json.key("replay_torque_Nm").value(e.replay_torque).key("replay_capacity_Nm").value(e.replay_capacity);
    json.key("window_peak_torque_Nm").value(e.window_peak_torque).key("window_peak_slip_rad_s").value(e.window_peak_slip);
    json.key("window_dissipation_J").value(e.window_dissipation).key("window_end_capacity_Nm").value(e.window_end_capacity);
    json.endObject();
  }
  json.endObject();
  if (!end.message.empty()) json.key("message").value(end.message);
  json.endObject();
  const ActuatedShiftProblem::Reach reach = r.statistics.reach.value_or(ActuatedShiftProblem::Reach{});
  json.key("reach_s").beginObject().key("torque").value(reach.torque).key("inertia").value(reach.inertia).endObject();
  json.key("actuator_width_fraction").value(r.pressure_problem->widthFraction());
  const ActuatedShiftProblem::Grid grid = r.statistics.pressure_grid.value_or(ActuatedShiftProblem::Grid{});
  json.key("grid").beginObject()
      .key("fill_intervals").value(grid.fill_intervals)
      .key("torque_intervals").value(grid.torque_intervals)
      .key("inertia_intervals").value(grid.inertia_intervals)
      .key("substeps").value(grid.substeps)
      .endObject();
  const ShiftResult::Statistics& st = r.statistics;
  json.key("ipopt_iterations").value(st.iterations).key("attempts").value(st.attempts);
  json.key("total_ipopt_iterations").value(st.total_iterations).key("total_solve_wall_time_s").value(st.total_wall_time);
  json.key("solve_wall_time_s").value(st.wall_time).key("solve_cpu_time_s").value(st.cpu_time).key("callback_time_s").value(st.callback_time);
  json.key("constraint_violation").value(st.constraint_violation);
  if (!r.message.empty()) json.key("message").value(r.message);
  json.endObject();
}

std::vector<std::string> plotActuatedShift(const std::string& prefix, const ActuatedShiftProblem& problem,
                                           const std::string& csv, const ActuatedShiftSolution& solution) {
  const std::vector<std::string> header = trajectoryHeader(problem);
  const std::vector<std::string> names = elementNames(problem);
  auto series = [&](const std::string& column, const std::string& title, const std::string& style) {
    return PlotSeries{csv, 1, columnOf(header, column), title, style, ""};
  };
  PlotPanel pressures{"pressure [bar]", {}, false}, torques{"torque, capacity [N m]", {}, false};
  for (const std::string& e : names) {
    pressures.series.push_back(series("p_" + e, "p " + e, "lines"));
    pressures.series.push_back(series("p_cmd_" + e, "command " + e, "steps"));
    torques.series.push_back(series("tau_" + e, "|tau| " + e, "lines"));
    torques.series.back().y_expression = "(abs($" + std::to_string(columnOf(header, "tau_" + e)) + "))";
    torques.series.push_back(series("C_" + e, "capacity " + e, "lines"));
  }
  std::vector<PlotMarker> markers;
  if (problem.hasFill()) markers.push_back({problem.fillTime(), "fill ends"});
  if (!solution.phase_start.empty())
    markers.push_back({solution.phase_start[static_cast<std::size_t>(problem.inertiaPhase())], "breakaway"});
  if (solution.replay.sync_time > 0.0) markers.push_back({solution.replay.sync_time, "sync"});
  const ShiftProblem& shift = problem.shiftProblem();
  const std::string title = shift.powertrain().name + ", " + shift.label() + " under pressure control at " +
                            JsonWriter::number(shift.speedKmh()) + " km/h";
  PlotPanel slips{"slip [rad/s]", {}, false};
  for (const std::string& e : names) slips.series.push_back(series("slip_" + e, "slip " + e, "lines"));
  const std::vector<std::pair<std::string, std::vector<PlotPanel>>> plots{
      {"pressures.png", {pressures, torques}},
      {"controls.png", {{"fuel u_f [mg]", {series("u_f", "u_f", "steps")}, false}, slips}},
      {"states.png",
       {{"speed [rad/s]", {series("w_e", "w_e", "lines"), series("w_t", "w_t", "lines")}, false},
        {"vehicle a = dw_w/dt [rad/s^2]", {series("a", "a", "lines")}, false}}}};
  std::vector<std::string> written;
  for (const auto& [name, panels] : plots) {
    PlotSpec spec{prefix + name, title, "time [s]", panels, markers};
    if (renderPlot(spec)) written.push_back(spec.png);
  }
  return written;
}

}  // namespace atshift
