// The simulator under pressure control (simulator.hpp, "Pressure control"; docs/model.md §19), on
// the actuated reference powertrain (gearboxes/a40g-hauler-actuated.yaml), 1→2 at 6 km/h:
//   - each pressure follows the closed form of its lag under a constant command;
//   - the off-going element (stuck at the steady point of gear 1) breaks away exactly when its
//     static capacity C(p(t), 0) falls to its steady holding torque, the time that the closed form
//     of the lag and the inverse of the static capacity give;
//   - a stuck element's capacity is C(p, 0), a slipping one's C(p, |slip|), and its torque opposes
//     its slip; an element that fills carries nothing until its fill ends, where a step ends;
//   - the energy account closes and no element motors;
//   - what pressure control cannot mean is rejected.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "atshift/formats/powertrain_loader.hpp"
#include "atshift/gearbox/gear_table.hpp"
#include "atshift/numerics/units.hpp"
#include "atshift/powertrain/powertrain_dynamics.hpp"
#include "atshift/powertrain/operating_point.hpp"
#include "atshift/simulation/shift_profile.hpp"
#include "atshift/simulation/simulator.hpp"
#include "support/allocation_counter.hpp"
#include "support/test_paths.hpp"

namespace atshift {
namespace {

const Powertrain& actuatedHauler() {
  static const Powertrain pt = loadPowertrain(testing::gearboxPath("a40g-hauler-actuated.yaml"));
  return pt;
}

struct OneTwo {
  const Powertrain& pt = actuatedHauler();
  const Shift& shift = *pt.gearTable().findShift(pt.gearbox(), "1", "2");
  const OperatingPoint start = steadyOperatingPoint(pt, shift.from, 6.0);
  int off = shift.off_going.front(), on = shift.on_coming.front();
  ClutchActuatorModel actuator(int e) const {
    return ClutchActuatorModel(*pt.gearbox().elements[e].actuator, pt.gearbox().elements[e].name);
  }
  double pMaxBar(int e) const { return pt.gearbox().elements[e].actuator->max_pressure / kPascalPerBar; }
  double tau(int e) const { return pt.gearbox().elements[e].actuator->time_constant; }

  /// B5 at p_max, K3 vented; K3 fills until `fill`.
  SimulationSetup setup(double fill) const {
    SimulationSetup s = shiftSetup(shift, start);
    s.pressures = Eigen::VectorXd::Zero(pt.gearbox().numElements());
    s.pressures[off] = pMaxBar(off);
    s.fill_until.assign(static_cast<std::size_t>(pt.gearbox().numElements()), 0.0);
    s.fill_until[static_cast<std::size_t>(on)] = fill;
    return s;
  }
  /// Constant commands from t = 0.
  ControlHistory commands(double c_off, double c_on) const {
    ControlHistory h;
    h.elements = {off, on};
    h.pressure_commands = true;
    h.times = {0.0};
    h.values.resize(1, 3);
    h.values << start.fuel, c_off, c_on;
    return h;
  }
};

SimulationOptions adaptive(double duration) {
  SimulationOptions o;
  o.integrator = Integrator::Adaptive;
  o.duration = duration;
  o.stop_on_interrupt = false;
  return o;
}

TEST(SimulationPressureControl, PressuresFollowTheirLagsAndTheOffGoingElementBreaksAwayAtItsSteadyHold) {
  const OneTwo s;
  ASSERT_EQ(s.pt.gearbox().elements[s.off].name, "B5");
  ASSERT_EQ(s.pt.gearbox().elements[s.on].name, "K3");
  const double c_on = 0.5 * s.actuator(s.on).returnSpringPressure() / kPascalPerBar;
  // B5 vented from p_max; K3 towards half its kiss point, filling throughout (it carries nothing).
  const SimulationResult r = simulate(s.pt, s.setup(10.0), s.commands(0.0, c_on), adaptive(0.3));
  for (const SimulationSample& sample : r.samples) {
    EXPECT_NEAR(sample.pressures[s.off], s.pMaxBar(s.off) * std::exp(-sample.t / s.tau(s.off)), 1e-7 * s.pMaxBar(s.off))
        << sample.t;
    EXPECT_NEAR(sample.pressures[s.on], c_on * (1.0 - std::exp(-sample.t / s.tau(s.on))), 1e-7 * s.pMaxBar(s.on)) << sample.t;
    EXPECT_EQ(sample.element_torques[s.on], 0.0) << sample.t;
    EXPECT_EQ(sample.element_capacities[s.on], 0.0) << sample.t;
  }
  // Gear 1 at its steady point holds B5's steady reaction until the breakaway: C(p*, 0) = |hold|
  // at p* = pressureForStaticCapacity(|hold|), reached at t* = tau·ln(p_max/p*).
  const Gearbox& box = s.pt.gearbox();
  const std::vector<int>& engaged = box.gears[s.shift.from].engaged;
  const auto slot = std::find(engaged.begin(), engaged.end(), s.off) - engaged.begin();
  const double hold = s.start.reaction_torques[slot];
  const double p_star = s.actuator(s.off).pressureForStaticCapacity(std::abs(hold)) / kPascalPerBar;
  const double t_star = s.tau(s.off) * std::log(s.pMaxBar(s.off) / p_star);
  ASSERT_FALSE(r.events.empty());
  EXPECT_EQ(r.events.front().element, s.off);
  EXPECT_EQ(r.events.front().kind, FrictionEventKind::Breakaway);
  EXPECT_NEAR(r.events.front().t, t_star, 1e-9) << "hold " << hold << " N·m, p* " << p_star << " bar";
  EXPECT_NEAR(std::abs(r.events.front().holding_torque), std::abs(hold), 1e-6 * std::abs(hold));
  // Stuck: C(p, 0); slipping: C(p, |slip|), its torque against its slip.
  int stuck = 0, slipping = 0;
  for (const SimulationSample& sample : r.samples) {
    const ClutchActuatorModel a = s.actuator(s.off);
    const double p = kPascalPerBar * sample.pressures[s.off];
    if (sample.t < t_star) {
      ++stuck;
      EXPECT_NEAR(sample.element_capacities[s.off], a.staticCapacity(p).value, 1e-9 * box.elements[s.off].capacity);
      EXPECT_EQ(sample.element_slips[s.off], 0.0);
      EXPECT_NEAR(sample.element_torques[s.off], hold, 1e-6 * std::abs(hold)) << sample.t;
    } else if (sample.t > t_star + 1e-6) {
      ++slipping;
      const double slip = sample.element_slips[s.off];
      const double C = a.capacity(p, std::abs(slip)).value;
      EXPECT_NEAR(sample.element_capacities[s.off], C, 1e-9 * box.elements[s.off].capacity) << sample.t;
      EXPECT_NEAR(std::abs(sample.element_torques[s.off]), C, 1e-9 * box.elements[s.off].capacity) << sample.t;
      EXPECT_GE(sample.element_power[s.off], 0.0) << sample.t;
    }
  }
  EXPECT_GT(stuck, 5);
  EXPECT_GT(slipping, 5);
  EXPECT_LT(r.energyResidualRelative(), 1e-6);
  EXPECT_GE(r.element_negative_dissipation.minCoeff(), -1e-9 * r.element_dissipation.cwiseAbs().maxCoeff());
}

TEST(SimulationPressureControl, AnElementCarriesNothingWhileItFillsAndAStepEndsWhereTheFillDoes) {
  const OneTwo s;
  const double fill = 0.1;
  const double c_on = s.actuator(s.on).returnSpringPressure() / kPascalPerBar + 3.0;
  // B5 held at p_max: gear 1 stays locked until K3, filled, pulls it off its steady point.
  for (const Integrator integrator : {Integrator::Adaptive, Integrator::RK4}) {
    SimulationOptions options = adaptive(0.15);
    options.integrator = integrator;
    options.step = 3e-4;  // RK4: 0.1 s is not a whole number of steps
    const SimulationResult r = simulate(s.pt, s.setup(fill), s.commands(s.pMaxBar(s.off), c_on), options);
    bool at_fill_end = false;
    int engaged = 0;
    for (const SimulationSample& sample : r.samples) {
      if (sample.t == fill) at_fill_end = true;
      // The pressure rises through the fill all the same: the lag does not know of it.
      EXPECT_NEAR(sample.pressures[s.on], c_on * (1.0 - std::exp(-sample.t / s.tau(s.on))), 1e-6 * s.pMaxBar(s.on));
      if (sample.t < fill) {
        EXPECT_EQ(sample.element_torques[s.on], 0.0) << sample.t;
      } else {
        ++engaged;
        const double slip = sample.element_slips[s.on];
        const double C = s.actuator(s.on).capacity(kPascalPerBar * sample.pressures[s.on], std::abs(slip)).value;
        EXPECT_GT(C, 0.0);
        EXPECT_NEAR(sample.element_torques[s.on], slip > 0 ? -C : C, 1e-9 * C) << sample.t;
      }
    }
    EXPECT_TRUE(at_fill_end) << "a step ends at the fill's end";
    EXPECT_GT(engaged, 5);
    // Once K3 carries torque, gear 1's engine side feels it: the engine slows.
    EXPECT_LT(r.samples.back().engine_speed, s.start.engine_speed - 1e-3);
  }
}

TEST(SimulationPressureControl, TheStepAllocatesNothingButTheSamples) {
  // Gear 1 held (B5 at p_max), K3 filling throughout: every step integrates both lags and
  // evaluates both capacities. Twice the steps may only add the second half's samples: seven
  // vectors each (those of torque control and the pressures), what storedEnergy allocates, and
  // the sample vector's growth.
  const OneTwo s;
  const ControlHistory commands = s.commands(s.pMaxBar(s.off), 0.5);
  auto allocations = [&](double duration) {
    SimulationOptions options;
    options.duration = duration;
    options.stop_on_interrupt = false;
    const long before = testing::heapAllocations();
    const SimulationResult result = simulate(s.pt, s.setup(10.0), commands, options);
    const long count = testing::heapAllocations() - before;
    EXPECT_TRUE(result.events.empty());
    return count;
  };
  ASSERT_TRUE(testing::allocationCounterWorks());
  const PowertrainDynamics model(s.pt, s.pt.gearbox().gears[s.shift.from].engaged, {});
  const Eigen::VectorXd x = model.stateFromBodySpeeds(s.start.engine_speed, s.start.body_speeds, s.start.torsion, s.start.wheel_speed);
  const long before_energy = testing::heapAllocations();
  EXPECT_GT(model.storedEnergy(x), 0.0);
  const long per_sample = 7 + (testing::heapAllocations() - before_energy);
  const long short_run = allocations(0.1), long_run = allocations(0.2);
  EXPECT_GE(long_run - short_run, per_sample * 1000);
  EXPECT_LE(long_run - short_run, per_sample * 1000 + 2);
}

TEST(SimulationPressureControl, RejectsWhatPressureControlCannotMean) {
  const OneTwo s;
  const ControlHistory commands = s.commands(s.pMaxBar(s.off), 0.0);
  const auto rejects = [&](const SimulationSetup& setup, const SimulationOptions& options, const std::string& what,
                           const Powertrain* pt = nullptr) {
    try {
      simulate(pt ? *pt : s.pt, setup, commands, options);
      ADD_FAILURE() << "accepted: " << what;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  SimulationOptions prescribed = adaptive(0.01);
  prescribed.friction = FrictionLaw::Prescribed;
  rejects(s.setup(0.0), prescribed, "Coulomb");
  SimulationSetup no_pressures = s.setup(0.0);
  no_pressures.pressures.resize(0);
  rejects(no_pressures, adaptive(0.01), "pressures must hold every element");
  SimulationSetup too_high = s.setup(0.0);
  too_high.pressures[s.off] = 1.01 * s.pMaxBar(s.off);
  rejects(too_high, adaptive(0.01), "initial pressure of B5");
  SimulationSetup negative_fill = s.setup(-1.0);
  rejects(negative_fill, adaptive(0.01), "fill of K3");
  SimulationSetup engaged = s.setup(0.0);
  engaged.engage_at_sync = {{s.on, 1000.0}};
  rejects(engaged, adaptive(0.01), "sync-triggered engagement");
  SimulationOptions no_width = adaptive(0.01);
  no_width.actuator_width_fraction = 0.0;
  rejects(s.setup(0.0), no_width, "actuator_width_fraction");
  // The torque-controlled hauler has no actuators.
  const Powertrain plain = loadPowertrain(testing::referencePowertrain());
  rejects(s.setup(0.0), adaptive(0.01), "has a command but no actuator", &plain);
}

}  // namespace
}  // namespace atshift
