#pragma once
// What simulate() checks of its inputs before it integrates (simulator.hpp): distinct locked and
// slipping elements, sync locks and engagements on slipping elements with a history column, every
// body's speed, an engine speed within its limit, a control history of one row per time and one
// column per control, and under pressure control the Coulomb law, an actuator per commanded
// element and initial pressures within [0, p_max]. Each failure is a std::invalid_argument whose
// message starts "simulate: " and names the element.

#include "atshift/powertrain/powertrain.hpp"
#include "atshift/simulation/simulator.hpp"

namespace atshift {

void checkSimulationSetup(const Powertrain& powertrain, const SimulationSetup& setup, const ControlHistory& controls,
                          const SimulationOptions& options);

}  // namespace atshift
