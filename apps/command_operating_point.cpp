// atshift operating-point POWERTRAIN --gear G --speed-kmh V [--grade PCT] [--pedal P] [--json]
// Without --pedal the steady point (road load); with it the quasi-steady accelerating point.
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include "atshift/core/input_error.hpp"
#include "atshift/io/json_writer.hpp"
#include "atshift/powertrain/operating_point.hpp"
#include "atshift/powertrain/quasi_steady_point.hpp"
#include "atshift/formats/powertrain_loader.hpp"
#include "atshift/powertrain/powertrain_dynamics.hpp"
#include "atshift/numerics/units.hpp"
#include "commands.hpp"
#include "domain_errors.hpp"
#include "shift_arguments.hpp"

namespace atshift::cli {
namespace {

struct Options {
  std::string powertrain, gear;
  double speed_kmh = 0.0, grade = 0.0;
  double pedal = 0.0;
  CLI::Option* pedal_option = nullptr;  ///< given: the quasi-steady point; not given: road load
  bool json = false;
};

int run(const Options& options) {
  checkOption(options.speed_kmh, "--speed-kmh", kVehicleSpeedKmh);
  checkOption(options.grade, "--grade", kGradePercent);
  const bool pedal = options.pedal_option->count() > 0;
  if (pedal) checkOption(options.pedal, "--pedal", kPedal);
  const Powertrain powertrain = loadPowertrain(options.powertrain);
  const int gear = powertrain.gearbox().findGear(options.gear);
  if (gear < 0) throw InputError("command line", 0, "--gear", "unknown gear '" + options.gear + "' in " + powertrain.gearbox_file);
  const OperatingPoint op = aboutPowertrainFile(powertrain, [&] {
    return pedal ? quasiSteadyOperatingPoint(powertrain, gear, options.speed_kmh, pedalFuel(powertrain, options.pedal),
                                             options.grade)
                 : steadyOperatingPoint(powertrain, gear, options.speed_kmh, options.grade);
  });
  const PowertrainDynamics model = PowertrainDynamics::inGear(powertrain, gear, options.grade);
  const Gearbox& box = powertrain.gearbox();
  const std::vector<int>& engaged = box.gears[gear].engaged;
  if (options.json) {
    JsonWriter json(std::cout);
    json.beginObject().key("powertrain").value(powertrain.name).key("gear").value(box.gears[gear].name);
    json.key("speed_kmh").value(op.speed_kmh).key("grade_percent").value(op.grade_percent);
    json.key("engine_rpm").value(op.engine_speed * kRadPerSecondToRpm);
    json.key("turbine_rpm").value(op.turbine_speed * kRadPerSecondToRpm);
    json.key("fuel_mg").value(op.fuel).key("phi").value(op.phi);
    json.key("engine_net_torque").value(op.indicated_torque - op.friction_torque);
    json.key("pump_torque").value(op.pump_torque).key("turbine_torque").value(op.turbine_torque);
    json.key("wheel_torque").value(op.wheel_torque);
    if (pedal) {
      json.key("pedal").value(options.pedal).key("acceleration_m_s2").value(op.acceleration);
      json.key("full_load").value(op.full_load);
    }
    json.key("states").beginObject();
    json.key("engine_speed").value(op.state[0]);
    for (int k = 0; k < model.state().d; ++k)
      json.key("w_" + box.bodies[model.coordinateBodies()[k]].name).value(op.state[1 + k]);
    json.key("shaft_torsion").value(op.state[model.state().torsion()]);
    json.key("wheel_speed").value(op.state[model.state().wheelSpeed()]);
    json.endObject().key("body_speeds").beginObject();
    for (int i = 0; i < box.numBodies(); ++i) json.key(box.bodies[i].name).value(op.body_speeds[i]);
    json.endObject().key("reaction_torques").beginObject();
    for (std::size_t l = 0; l < engaged.size(); ++l) json.key(box.elements[engaged[l]].name).value(op.reaction_torques[l]);
    json.endObject().endObject();
    return kExitOk;
  }
  std::printf("%s, gear %s at %g km/h%s\n", powertrain.name.c_str(), box.gears[gear].name.c_str(), op.speed_kmh,
              gradeText(op.grade_percent).c_str());
  std::printf("  engine   %8.1f rpm   fuel %.3f mg   net torque %.1f N·m\n", op.engine_speed * kRadPerSecondToRpm, op.fuel,
              op.indicated_torque - op.friction_torque);
  std::printf("  turbine  %8.1f rpm   phi %.4f   pump torque %.1f N·m   turbine torque %.1f N·m\n",
              op.turbine_speed * kRadPerSecondToRpm, op.phi, op.pump_torque, op.turbine_torque);
  std::printf("  wheel    %8.4f rad/s   wheel torque %.1f N·m   shaft torsion %.6f rad\n", op.wheel_speed, op.wheel_torque,
              op.torsion);
  if (pedal)
    std::printf("  pedal %.3f: accelerating at %.4f m/s²%s\n", options.pedal, op.acceleration,
                op.full_load ? " (fuel capped at the full-load curve)" : "");
  std::printf("  states   w_e %.4f", op.state[0]);
  for (int k = 0; k < model.state().d; ++k)
    std::printf("  w_%s %.4f", box.bodies[model.coordinateBodies()[k]].name.c_str(), op.state[1 + k]);
  std::printf("  x_flex %.6g  w_w %.4f\n  reaction torques:", op.state[model.state().torsion()],
              op.state[model.state().wheelSpeed()]);
  for (std::size_t l = 0; l < engaged.size(); ++l)
    std::printf("  %s %.1f N·m", box.elements[engaged[l]].name.c_str(), op.reaction_torques[l]);
  std::printf("\n");
  return kExitOk;
}

}  // namespace

void registerOperatingPoint(CLI::App& app, Action& action) {
  auto options = std::make_shared<Options>();
  CLI::App* command = app.add_subcommand("operating-point", "Steady (road load) or quasi-steady (--pedal) operating point in a gear at a vehicle speed");
  command->add_option("POWERTRAIN", options->powertrain, "powertrain file (atshift-powertrain/1)")->required();
  command->add_option("--gear", options->gear, "gear name")->required();
  command->add_option("--speed-kmh", options->speed_kmh, "vehicle speed [km/h]")->required();
  command->add_option("--grade", options->grade, "road grade [%], positive uphill (default 0)");
  options->pedal_option = command->add_option("--pedal", options->pedal,
                      "pedal position in [0, 1]: the fuel p·fuel_max and the quasi-steady accelerating point "
                      "(default: the steady point at road load)");
  command->add_flag("--json", options->json, "write JSON");
  command->callback([options, &action] { action = [options] { return run(*options); }; });
}

}  // namespace atshift::cli
