#include "atshift/reporting/simulation_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ostream>
#include <vector>

#include "atshift/core/interrupt.hpp"
#include "atshift/io/atomic_file.hpp"
#include "atshift/io/json_writer.hpp"
#include "atshift/numerics/units.hpp"

namespace atshift {
namespace {

void writeTrajectory(std::ostream& out, const Powertrain& pt, const ControlHistory& history, const SimulationResult& result) {
  const Gearbox& box = pt.gearbox();
  out << "t,phase,w_e";
  for (const Body& b : box.bodies) out << ",w_" << b.name;
  out << ",x_flex,w_w,u_f";
  // Torque control: each column u_<element>; pressure control: its command p_cmd_<element> [bar],
  // then its pressure p_<element> [bar] and capacity C_<element> [N·m].
  const bool pressures = history.pressure_commands;
  for (int e : history.elements) out << (pressures ? ",p_cmd_" : ",u_") << box.elements[e].name;
  if (pressures)
    for (int e : history.elements) out << ",p_" << box.elements[e].name << ",C_" << box.elements[e].name;
  for (const ShiftElement& e : box.elements) out << ",T_" << e.name;
  for (const ShiftElement& e : box.elements) out << ",slip_" << e.name;
  for (const ShiftElement& e : box.elements) out << ",P_" << e.name;
  // The fuel as applied (the rev limiter's where it holds the engine, simulator.hpp) and whether
  // it holds: last, so that the columns before keep their places.
  out << ",T_t,T_p,phi,T_w,a,da_dt,E_stored,u_f_applied,rev_limited\n";
  char cell[32];
  auto put = [&](double v) {
    std::snprintf(cell, sizeof cell, ",%.10g", v);
    out << cell;
  };
  std::size_t rows = 0;
  for (const SimulationSample& s : result.samples) {
    if (++rows % 4096 == 0 && interruptRequested()) throw SimulationWriteInterrupted{};
    std::snprintf(cell, sizeof cell, "%.10g", s.t);
    out << cell << ',' << s.phase;
    put(s.engine_speed);
    for (int i = 0; i < s.body_speeds.size(); ++i) put(s.body_speeds[i]);
    put(s.torsion);
    put(s.wheel_speed);
    for (int c = 0; c < s.controls.size(); ++c) put(s.controls[c]);
    if (pressures)
      for (int e : history.elements) {
        put(s.pressures[e]);
        put(s.element_capacities[e]);
      }
    for (int e = 0; e < s.element_torques.size(); ++e) put(s.element_torques[e]);
    for (int e = 0; e < s.element_slips.size(); ++e) put(s.element_slips[e]);
    for (int e = 0; e < s.element_power.size(); ++e) put(s.element_power[e]);
    for (double v : {s.turbine_torque, s.pump_torque, s.phi, s.wheel_torque, s.acceleration, s.jerk, s.stored_energy}) put(v);
    put(s.fuel);
    out << (s.rev_limited ? ",1\n" : ",0\n");
  }
}

void writeSummary(std::ostream& out, const SimulationRunDescription& run, const Powertrain& pt, const Shift& shift,
                  const SimulationResult& result) {
  const Gearbox& box = pt.gearbox();
  const auto& samples = result.samples;
  double jerk_integral = 0.0;
  const int E = box.numElements();
  std::vector<double> peak(E, 0.0);
  std::vector<char> slipped(E, 0), locked(E, 0);
  for (const SimulationPhase& p : result.phases) {
    for (int e : p.slipping) slipped[e] = 1;
    for (int e : p.locked) locked[e] = 1;
  }
  for (std::size_t k = 0; k < samples.size(); ++k) {
    for (int e = 0; e < E; ++e) peak[e] = std::max(peak[e], std::abs(samples[k].element_torques[e]));
    if (k == 0) continue;
    const double dt = samples[k].t - samples[k - 1].t;
    jerk_integral += 0.5 * dt * (samples[k].jerk * samples[k].jerk + samples[k - 1].jerk * samples[k - 1].jerk);
  }
  JsonWriter json(out);
  json.beginObject().key("powertrain").value(pt.name).key("shift").value(run.shift);
  json.key("speed_kmh").value(run.speed_kmh).key("grade_percent").value(run.grade_percent);
  json.key("integrator").value(run.integrator).key("step").value(run.step).key("duration").value(run.duration);
  json.key("profile");
  if (run.profile.empty()) json.null(); else json.value(run.profile);
  json.key("pedal");
  if (run.pedal_given) json.value(run.pedal); else json.null();
  json.key("friction").value(toString(result.friction));
  json.key("controls").value(run.pressure_commands ? "pressure" : "torque");
  json.key("steps").value(result.steps).key("rejected_steps").value(result.rejected_steps);
  json.key("synchronised").value(result.synchronised).key("sync_time").beginObject();
  for (std::size_t k = 0; k < shift.on_coming.size(); ++k) {
    json.key(box.elements[shift.on_coming[k]].name);
    if (std::isnan(result.sync_times[k])) json.null(); else json.value(result.sync_times[k]);
  }
  json.endObject().key("final_phase").value(result.phases.back().label);
  auto names = [&](const std::vector<int>& elements) {
    json.beginArray();
    for (int e : elements) json.value(box.elements[e].name);
    json.endArray();
  };
  json.key("phases").beginArray();
  for (const SimulationPhase& p : result.phases) {
    json.beginObject().key("start").value(p.start_time).key("label").value(p.label).key("locked");
    names(p.locked);
    json.key("slipping");
    names(p.slipping);
    json.endObject();
  }
  json.endArray();
  json.key("events").beginArray();
  for (const FrictionEvent& event : result.events)
    json.beginObject().key("element").value(box.elements[event.element].name).key("kind").value(toString(event.kind))
        .key("t").value(event.t).key("holding_torque").value(event.holding_torque).key("capacity").value(event.capacity)
        .endObject();
  json.endArray();
  const EnergyAccount& energy = samples.back().energy;
  json.key("energy_J").beginObject().key("engine_indicated").value(energy.engine).key("engine_friction").value(energy.friction)
      .key("converter").value(energy.converter).key("shift_elements").value(energy.elements).key("shaft_damping").value(energy.damping)
      .key("road").value(energy.road).key("stored_change").value(samples.back().stored_energy - samples.front().stored_energy)
      .key("balance_residual_relative").value(result.energyResidualRelative()).endObject();
  json.key("jerk_integral").value(jerk_integral);
  // The rev limiter (simulator.hpp): where it held the engine at the top of its speed range.
  double limited_time = 0.0;
  json.key("rev_limiter").beginObject().key("speed_limit_rpm").value(pt.engine.speedMax() * kRadPerSecondToRpm);
  json.key("intervals").beginArray();
  for (const auto& [start, end] : result.rev_limited) {
    json.beginArray().value(start).value(end).endArray();
    limited_time += end - start;
  }
  json.endArray().key("time_at_limit_s").value(limited_time).endObject();
  // Per element that slipped at some time: what it dissipated, and what it put in as a motor.
  const Eigen::VectorXd negative = negativeDissipation(result);
  json.key("energy_dissipated_J").beginObject();
  for (int e = 0; e < E; ++e) if (slipped[e]) json.key(box.elements[e].name).value(result.element_dissipation[e]);
  json.endObject().key("negative_dissipation_J").beginObject();
  for (int e = 0; e < E; ++e) if (slipped[e]) json.key(box.elements[e].name).value(negative[e]);
  json.endObject().key("peak_element_torque").beginObject();
  for (int e = 0; e < E; ++e) if (peak[e] != 0.0) json.key(box.elements[e].name).value(peak[e]);
  json.endObject().key("locked_reaction").beginObject();
  for (int e = 0; e < E; ++e)
    if (locked[e])
      json.key(box.elements[e].name).beginObject().key("peak").value(result.peak_locked_torque[e])
          .key("capacity").value(box.elements[e].capacity)
          .key("exceeds_capacity").value(result.peak_locked_torque[e] > box.elements[e].capacity).endObject();
  json.endObject().key("capacity_exceeded");
  names(result.capacity_exceeded);
  json.endObject();
}

}  // namespace

void writeSimulationTrajectoryCsv(const std::string& path, const Powertrain& powertrain, const ControlHistory& history,
                                  const SimulationResult& result) {
  writeFileAtomically(path, [&](std::ostream& out) { writeTrajectory(out, powertrain, history, result); });
}

void writeSimulationSummary(const std::string& path, const SimulationRunDescription& run, const Powertrain& powertrain,
                            const Shift& shift, const SimulationResult& result) {
  writeFileAtomically(path, [&](std::ostream& out) { writeSummary(out, run, powertrain, shift, result); });
}

}  // namespace atshift
