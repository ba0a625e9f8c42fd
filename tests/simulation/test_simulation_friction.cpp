// The simulator's friction law (simulator.hpp): Coulomb stick-slip never makes an
// element a motor, over seeded random control histories on the reference powertrain; stuck
// elements hold within their capacity and slipping ones oppose their slip; a breakaway
// happens when the capacity falls to the steady holding torque that the operating point
// predicts, and the element sticks again where its slip returns to zero; the built-in 1→2
// profile under both laws (Prescribed reproduces the old −2.19 J of B5); the built-in 2→1
// flare's engagement at synchronisation under both laws, with and without it, and with a
// capacity below the hold; the start rules, the event cap, capacity exceedance, the checks of
// the engagements, the dynamics kept per locked set and the allocation-free step.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <tuple>

#include "atshift/gearbox/gear_table.hpp"
#include "atshift/formats/powertrain_loader.hpp"
#include "atshift/simulation/shift_profile.hpp"
#include "atshift/simulation/simulator.hpp"
#include "support/allocation_counter.hpp"
#include "support/reference_powertrain.hpp"
#include "support/test_paths.hpp"

namespace atshift {
namespace {

using SimulationFriction = testing::ReferencePowertrainTest;

bool lockedIn(const SimulationResult& result, const SimulationSample& s, int e) {
  const std::vector<int>& locked = result.phases[static_cast<std::size_t>(s.phase)].locked;
  return std::find(locked.begin(), locked.end(), e) != locked.end();
}

/// The largest power an element can reach in the run: its capacity times the largest body speed.
double powerScale(const Gearbox& box, const SimulationResult& result) {
  double speed = 0.0, capacity = 0.0;
  for (const SimulationSample& s : result.samples) speed = std::max(speed, s.body_speeds.cwiseAbs().maxCoeff());
  for (const ShiftElement& e : box.elements) capacity = std::max(capacity, e.capacity);
  return speed * capacity;
}

struct FrictionStats {
  double worst_power = 0.0;     ///< most negative sampled power relative to powerScale
  double worst_negative = 0.0;  ///< most negative ∫min(0, P) relative to the dissipated energy
  double worst_hold = 0.0;      ///< largest (|hold| − C) / capacity while stuck
  double worst_opposition = 0.0;
  double worst_balance = 0.0;
};

/// Checks the Coulomb law at every sample of `result` and returns the worst figures.
FrictionStats checkCoulomb(const Powertrain& pt, const ControlHistory& history, const SimulationSetup& setup,
                           const SimulationResult& result, double stick_tolerance) {
  const Gearbox& box = pt.gearbox();
  const double scale = powerScale(box, result);
  FrictionStats stats;
  for (const SimulationSample& s : result.samples) {
    for (int e = 0; e < box.numElements(); ++e) {
      stats.worst_power = std::min(stats.worst_power, s.element_power[e] / scale);
      const int column = history.columnOf(e);
      const bool participates = std::find(setup.slipping.begin(), setup.slipping.end(), e) != setup.slipping.end();
      if (!participates) continue;
      const double C = column >= 0 ? std::abs(s.controls[column]) : 0.0;
      const double tau = s.element_torques[e], slip = s.element_slips[e];
      if (lockedIn(result, s, e)) {
        const double limit = C * (1.0 + stick_tolerance) + stick_tolerance * box.elements[e].capacity;
        stats.worst_hold = std::max(stats.worst_hold, (std::abs(tau) - limit) / box.elements[e].capacity);
      } else {
        // Coulomb: the magnitude is the capacity, and the sign opposes the slip.
        EXPECT_NEAR(std::abs(tau), C, 1e-12 * box.elements[e].capacity) << box.elements[e].name << " at " << s.t;
        stats.worst_opposition = std::max(stats.worst_opposition, tau * slip / scale);
      }
    }
  }
  double dissipated = 1.0;
  for (int e = 0; e < box.numElements(); ++e) dissipated = std::max(dissipated, std::abs(result.element_dissipation[e]));
  for (int e = 0; e < box.numElements(); ++e)
    stats.worst_negative = std::min(stats.worst_negative, result.element_negative_dissipation[e] / dissipated);
  stats.worst_balance = result.energyResidualRelative();
  return stats;
}

/// A random piecewise-linear history for the shift: fuel in [0, 2·steady], each element's
/// torque through random knots in [−amplitude, amplitude] (sign changes included).
ControlHistory randomHistory(std::mt19937& rng, const Shift& up, const OperatingPoint& op, double duration,
                             double amplitude, double fuel_max) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  ControlHistory h;
  h.elements = up.off_going;
  h.elements.insert(h.elements.end(), up.on_coming.begin(), up.on_coming.end());
  const int knots = 2 + static_cast<int>(unit(rng) * 6);
  h.times.push_back(0.0);
  for (int k = 1; k < knots; ++k) h.times.push_back(duration * (k + 0.8 * (unit(rng) - 0.5)) / knots);
  h.times.push_back(duration);
  h.values.resize(static_cast<int>(h.times.size()), h.columns());
  for (int r = 0; r < h.values.rows(); ++r) {
    h.values(r, 0) = std::min(fuel_max, 2.0 * op.fuel * unit(rng));
    for (int c = 1; c < h.columns(); ++c) h.values(r, c) = amplitude * (2.0 * unit(rng) - 1.0);
  }
  return h;
}

TEST_F(SimulationFriction, CoulombNeverMotorsOverRandomHistories) {
  // 150 random histories (50 per shift: 1→2 and 4→5 swap one element, 2→3 two), RK4 at
  // 2e-4 s, every tenth with the adaptive integrator. Amplitudes of 3000 N·m reach about a
  // third of the capacities and keep the engine and converter inside their tables for 0.2 s.
  std::mt19937 rng(20250611);
  FrictionStats worst;
  int runs = 0, adaptive_runs = 0, motoring_prescribed = 0, prescribed_left_tables = 0;
  int kinds[3] = {0, 0, 0};
  for (const auto& [from, to, speed] :
       std::vector<std::tuple<std::string, std::string, double>>{{"1", "2", 6.0}, {"4", "5", 15.0}, {"2", "3", 6.0}}) {
    const Shift& up = shift(from, to);
    const OperatingPoint op = steadyOperatingPoint(*powertrain, up.from, speed);
    const SimulationSetup setup = shiftSetup(up, op);
    for (int k = 0; k < 50; ++k) {
      SCOPED_TRACE(from + "-" + to + " history " + std::to_string(k));
      const ControlHistory history = randomHistory(rng, up, op, 0.2, 3000.0, powertrain->engine.fuelMax());
      SimulationOptions options;
      options.duration = 0.2;
      options.step = 2e-4;
      if (k % 10 == 0) {
        options.integrator = Integrator::Adaptive;
        options.relative_tolerance = options.absolute_tolerance = 1e-9;
        ++adaptive_runs;
      }
      SimulationResult result;
      ASSERT_NO_THROW(result = simulate(*powertrain, setup, history, options));
      ++runs;
      const FrictionStats stats = checkCoulomb(*powertrain, history, setup, result, options.stick_tolerance);
      worst.worst_power = std::min(worst.worst_power, stats.worst_power);
      worst.worst_negative = std::min(worst.worst_negative, stats.worst_negative);
      worst.worst_hold = std::max(worst.worst_hold, stats.worst_hold);
      worst.worst_opposition = std::max(worst.worst_opposition, stats.worst_opposition);
      worst.worst_balance = std::max(worst.worst_balance, stats.worst_balance);
      for (const FrictionEvent& event : result.events) ++kinds[static_cast<int>(event.kind)];
      // At a reversal the holding torque did not fit, and the slip does change sign there.
      for (const FrictionEvent& event : result.events) {
        if (event.kind != FrictionEventKind::Reversal) continue;
        EXPECT_GT(std::abs(event.holding_torque), event.capacity);
        double before = 0.0, after = 0.0;
        for (const SimulationSample& sample : result.samples) {
          if (sample.t < event.t - 1e-12) before = sample.element_slips[event.element];
          if (after == 0.0 && sample.t > event.t + 1e-12) after = sample.element_slips[event.element];
        }
        EXPECT_LT(before * after, 0.0) << "reversal of " << powertrain->gearbox().elements[event.element].name << " at " << event.t;
      }
      // The same history as prescribed torques, sign included: the same checks see the motoring.
      SimulationOptions prescribed = options;
      prescribed.friction = FrictionLaw::Prescribed;
      try {
        if (negativeDissipation(simulate(*powertrain, setup, history, prescribed)).minCoeff() < -1.0) ++motoring_prescribed;
      } catch (const std::domain_error&) {
        ++prescribed_left_tables;  // the motoring elements overspeed the engine or the turbine
      }
    }
  }
  std::printf("%d runs (%d adaptive): worst sampled power %.2g of capacity·speed, worst negative dissipation %.2g of "
              "the dissipated energy, worst stuck excess %.2g of capacity, worst tau·slip %.2g, worst energy residual "
              "%.2g; events: %d stick, %d breakaway, %d reversal; prescribed: %d motor by more than 1 J, %d leave a table\n",
              runs, adaptive_runs, worst.worst_power, worst.worst_negative, worst.worst_hold, worst.worst_opposition,
              worst.worst_balance, kinds[0], kinds[1], kinds[2], motoring_prescribed, prescribed_left_tables);
  EXPECT_EQ(runs, 150);
  // Sampled power: the samples around an event are either side of its bisection interval,
  // where the law holds exactly; what is left is the round-off of slip = w_first − w_second.
  EXPECT_GE(worst.worst_power, -1e-12);
  // The quadrature sees the stage states of the step that ends at a zero crossing, which can
  // overshoot zero slip by the step's truncation error (measured 1.1e-8).
  EXPECT_GE(worst.worst_negative, -1e-7);
  EXPECT_LE(worst.worst_hold, 0.0);          // stuck: |hold| <= C·(1 + tol) + tol·capacity
  EXPECT_LE(worst.worst_opposition, 1e-12);  // slipping: tau·slip <= 0
  EXPECT_LE(worst.worst_balance, 1e-7);
  // Every kind of event happened (the law's branches were exercised), and the histories
  // would motor as prescribed torques (the checks can fail).
  EXPECT_GT(kinds[0], 100);
  EXPECT_GT(kinds[1], 100);
  EXPECT_GT(kinds[2], 0);
  EXPECT_GT(motoring_prescribed + prescribed_left_tables, runs / 2);
  EXPECT_GT(motoring_prescribed, runs / 3);
}

/// Gear 1 held by K1 and B4, with B5 as a controlled element, from the steady point at 6 km/h.
struct GearOneWithB5 {
  OperatingPoint op;
  SimulationSetup setup;
  double hold = 0.0;  ///< B5's steady reaction torque, from the operating point
};

GearOneWithB5 gearOneWithB5(const Powertrain& pt) {
  GearOneWithB5 g;
  const int gear = pt.gearbox().findGear("1"), B5 = pt.gearbox().findElement("B5");
  g.op = steadyOperatingPoint(pt, gear, 6.0);
  const std::vector<int>& engaged = pt.gearbox().gears[gear].engaged;
  for (std::size_t k = 0; k < engaged.size(); ++k) {
    if (engaged[k] == B5) g.hold = g.op.reaction_torques[static_cast<int>(k)];
    else g.setup.locked.push_back(engaged[k]);
  }
  g.setup.slipping = {B5};
  g.setup.engine_speed = g.op.engine_speed;
  g.setup.body_speeds = g.op.body_speeds;
  g.setup.torsion = g.op.torsion;
  g.setup.wheel_speed = g.op.wheel_speed;
  return g;
}

/// Fuel held at `fuel`; B5's column through (times, capacities · sign).
ControlHistory b5History(const Powertrain& pt, double fuel, const std::vector<double>& times,
                         const std::vector<double>& capacities, double sign = 1.0) {
  ControlHistory h;
  h.elements = {pt.gearbox().findElement("B5")};
  h.times = times;
  h.values.resize(static_cast<int>(times.size()), 2);
  for (std::size_t r = 0; r < times.size(); ++r) h.values.row(static_cast<int>(r)) << fuel, sign * capacities[r];
  return h;
}

TEST_F(SimulationFriction, BreakawayWhereTheCapacityFallsToTheSteadyHoldAndStickWhereTheSlipReturnsToZero) {
  // B5 holds gear 1 at its steady reaction R (from the operating point, which the simulator
  // does not use). Its capacity ramps from 1.5|R| down to 0.5|R| over 0.1 s and back up to
  // 1.5|R| by 0.2 s. While stuck the powertrain stays at the steady point, so B5 breaks away
  // where C(t) = |R|, at t = 0.05 s (less the stick tolerance's share); it slips in the
  // direction −sign(R), and sticks again where the slip comes back to zero.
  const GearOneWithB5 g = gearOneWithB5(*powertrain);
  const double R = g.hold, C0 = 1.5 * std::abs(R), C1 = 0.5 * std::abs(R);
  const int B5 = element("B5");
  const ControlHistory history = b5History(*powertrain, g.op.fuel, {0.0, 0.1, 0.2, 0.4}, {C0, C1, C0, C0}, -1.0);
  SimulationOptions options;
  options.duration = 0.4;
  const SimulationResult result = simulate(*powertrain, g.setup, history, options);
  ASSERT_EQ(result.events.size(), 2u);
  const FrictionEvent& breakaway = result.events[0];
  const FrictionEvent& stick = result.events[1];
  EXPECT_EQ(breakaway.kind, FrictionEventKind::Breakaway);
  EXPECT_EQ(breakaway.element, B5);
  // Breakaway where the stick threshold C·(1 + tol) + tol·capacity falls below |R|.
  const double tol = options.stick_tolerance;
  const double C_break = (std::abs(R) - tol * powertrain->gearbox().elements[B5].capacity) / (1.0 + tol);
  const double predicted = 0.1 * (C0 - C_break) / (C0 - C1);
  std::printf("breakaway at %.12f s, predicted %.12f s; hold %.9g N·m, steady %.9g N·m; stick at %.9f s\n", breakaway.t,
              predicted, breakaway.holding_torque, R, stick.t);
  EXPECT_NEAR(breakaway.t, predicted, 1e-9);
  EXPECT_NEAR(breakaway.holding_torque, R, 1e-9 * std::abs(R));
  EXPECT_EQ(stick.kind, FrictionEventKind::Stick);
  EXPECT_EQ(stick.element, B5);
  EXPECT_GT(stick.t, 0.1);  // the slip accelerates until C exceeds |R| again, then decelerates
  EXPECT_LE(std::abs(stick.holding_torque), stick.capacity);
  // The phases: gear 1, B5 slipping, gear 1 again, with two dynamics kept for the run.
  ASSERT_EQ(result.phases.size(), 3u);
  EXPECT_EQ(result.phases[0].label, "gear 1");
  EXPECT_EQ(result.phases[2].label, "gear 1");
  EXPECT_EQ(result.dynamics_built, 2);

  const double w_scale = g.op.body_speeds.cwiseAbs().maxCoeff();
  double last_slip_before = 0.0, t_last_before = 0.0, second_last_slip = 0.0, t_second_last = 0.0;
  for (const SimulationSample& s : result.samples) {
    const double slip = s.element_slips[B5];
    if (s.t < breakaway.t || s.t > stick.t) {
      EXPECT_LE(std::abs(slip), 1e-9 * w_scale) << "stuck at " << s.t;
    } else if (s.t > breakaway.t && s.t < stick.t) {
      EXPECT_LT(slip * R, 0.0) << "the slip runs opposite to the holding torque, at " << s.t;
      EXPECT_GE(s.element_power[B5], 0.0);
      second_last_slip = last_slip_before;
      t_second_last = t_last_before;
      last_slip_before = slip;
      t_last_before = s.t;
    }
  }
  // The zero crossing that the last two slipping samples extrapolate to is where it stuck.
  const double crossing = t_last_before - last_slip_before * (t_last_before - t_second_last) / (last_slip_before - second_last_slip);
  EXPECT_NEAR(crossing, stick.t, options.step);
  EXPECT_GT(stick.t, t_last_before);

  // Independent of the event logic: from the state just after the breakaway, the old
  // prescribed path with B5's torque sign(R)·C(t) (Coulomb's while it slips) and B5 as
  // lock_on_sync must synchronise at the same time.
  std::size_t after = 0;
  while (!(result.samples[after].t == breakaway.t && result.samples[after].phase == 1)) ++after;
  const SimulationSample& s0 = result.samples[after];
  SimulationSetup replay_setup = g.setup;
  replay_setup.lock_on_sync = {B5};
  replay_setup.engine_speed = s0.engine_speed;
  replay_setup.body_speeds = s0.body_speeds;
  replay_setup.torsion = s0.torsion;
  replay_setup.wheel_speed = s0.wheel_speed;
  const double t_b = breakaway.t;
  const double C_b = C0 + (C1 - C0) * t_b / 0.1;
  const ControlHistory replay_history =
      b5History(*powertrain, g.op.fuel, {0.0, 0.1 - t_b, 0.2 - t_b, 0.4 - t_b}, {C_b, C1, C0, C0}, R > 0 ? 1.0 : -1.0);
  SimulationOptions replay_options = options;
  replay_options.friction = FrictionLaw::Prescribed;
  replay_options.duration = 0.4 - t_b;
  const SimulationResult replay = simulate(*powertrain, replay_setup, replay_history, replay_options);
  ASSERT_TRUE(replay.synchronised);
  EXPECT_NEAR(t_b + replay.sync_times[0], stick.t, 1e-9);
  EXPECT_NEAR(replay.element_dissipation[B5], result.element_dissipation[B5], 1e-6 * result.element_dissipation[B5]);

  // The adaptive integrator finds the same events.
  SimulationOptions adaptive = options;
  adaptive.integrator = Integrator::Adaptive;
  adaptive.relative_tolerance = adaptive.absolute_tolerance = 1e-10;
  const SimulationResult check = simulate(*powertrain, g.setup, history, adaptive);
  ASSERT_EQ(check.events.size(), 2u);
  EXPECT_NEAR(check.events[0].t, breakaway.t, 1e-9);
  EXPECT_NEAR(check.events[1].t, stick.t, 1e-6);
}

TEST_F(SimulationFriction, TheSignOfTheHistoryIsIgnoredUnderCoulomb) {
  const GearOneWithB5 g = gearOneWithB5(*powertrain);
  const double C0 = 1.5 * std::abs(g.hold), C1 = 0.5 * std::abs(g.hold);
  SimulationOptions options;
  options.duration = 0.3;
  const SimulationResult a =
      simulate(*powertrain, g.setup, b5History(*powertrain, g.op.fuel, {0.0, 0.1, 0.2}, {C0, C1, C0}, 1.0), options);
  const SimulationResult b =
      simulate(*powertrain, g.setup, b5History(*powertrain, g.op.fuel, {0.0, 0.1, 0.2}, {C0, C1, C0}, -1.0), options);
  ASSERT_EQ(a.samples.size(), b.samples.size());
  EXPECT_EQ(a.samples.back().body_speeds, b.samples.back().body_speeds);
  EXPECT_EQ(a.samples.back().element_torques, b.samples.back().element_torques);
  // Under Prescribed the sign is the torque's: the two differ.
  options.friction = FrictionLaw::Prescribed;
  const SimulationResult c =
      simulate(*powertrain, g.setup, b5History(*powertrain, g.op.fuel, {0.0, 0.1, 0.2}, {C0, C1, C0}, 1.0), options);
  const SimulationResult d =
      simulate(*powertrain, g.setup, b5History(*powertrain, g.op.fuel, {0.0, 0.1, 0.2}, {C0, C1, C0}, -1.0), options);
  EXPECT_NE(c.samples.back().body_speeds, d.samples.back().body_speeds);
}

TEST_F(SimulationFriction, AnElementThatCannotHoldAtTheStartBreaksAwayAtOnce) {
  const GearOneWithB5 g = gearOneWithB5(*powertrain);
  const int B5 = element("B5");
  const double C = 0.5 * std::abs(g.hold);
  SimulationOptions options;
  options.duration = 0.01;
  const SimulationResult result =
      simulate(*powertrain, g.setup, b5History(*powertrain, g.op.fuel, {0.0}, {C}), options);
  ASSERT_FALSE(result.events.empty());
  EXPECT_EQ(result.events[0].kind, FrictionEventKind::Breakaway);
  EXPECT_EQ(result.events[0].t, 0.0);
  EXPECT_NEAR(result.events[0].holding_torque, g.hold, 1e-9 * std::abs(g.hold));
  EXPECT_EQ(result.events[0].capacity, C);
  // The first sample is already slipping, with the capacity's torque against the coming slip.
  const SimulationSample& first = result.samples.front();
  EXPECT_FALSE(lockedIn(result, first, B5));
  EXPECT_DOUBLE_EQ(first.element_torques[B5], g.hold > 0 ? C : -C);
  EXPECT_LT(result.samples.back().element_slips[B5] * g.hold, 0.0);
}

TEST_F(SimulationFriction, BuiltInOneTwoProfileUnderBothLaws) {
  const Shift& up = shift("1", "2");
  const OperatingPoint op = steadyOperatingPoint(*powertrain, up.from, 6.0);
  const ControlHistory history = shiftProfile(*powertrain, up, op, ShiftProfileOptions{});
  const int B5 = element("B5"), K3 = element("K3"), K1 = element("K1"), B4 = element("B4");
  SimulationOptions options;  // the CLI's defaults: RK4 at 1e-4 s for 1 s
  const SimulationResult coulomb = simulate(*powertrain, shiftSetup(up, op), history, options);
  options.friction = FrictionLaw::Prescribed;
  const SimulationResult prescribed = simulate(*powertrain, shiftSetup(up, op), history, options);

  // Coulomb: B5 holds gear 1 until its falling capacity meets its (falling) holding torque,
  // then slips and dissipates; K3 sticks at synchronisation.
  EXPECT_EQ(coulomb.phases.front().label, "gear 1");
  ASSERT_EQ(coulomb.events.size(), 2u);
  EXPECT_EQ(coulomb.events[0].element, B5);
  EXPECT_EQ(coulomb.events[0].kind, FrictionEventKind::Breakaway);
  EXPECT_EQ(coulomb.events[1].element, K3);
  EXPECT_EQ(coulomb.events[1].kind, FrictionEventKind::Stick);
  EXPECT_TRUE(coulomb.synchronised);
  EXPECT_EQ(coulomb.sync_times[0], coulomb.events[1].t);
  EXPECT_EQ(coulomb.phases.back().label, "gear 2");
  EXPECT_GT(coulomb.element_dissipation[B5], 0.0);
  EXPECT_GE(negativeDissipation(coulomb).minCoeff(), 0.0);
  for (const SimulationPhase& phase : coulomb.phases)
    for (int e : {K1, B4}) EXPECT_NE(std::find(phase.locked.begin(), phase.locked.end(), e), phase.locked.end());
  EXPECT_TRUE(coulomb.capacity_exceeded.empty());

  // Prescribed: the old behaviour, B5 motoring by 2.19 J; the sync time is the old
  // implementation's to the last digit (measured with it on this profile).
  EXPECT_EQ(prescribed.events.size(), 1u);
  EXPECT_TRUE(prescribed.synchronised);
  EXPECT_NEAR(prescribed.sync_times[0], 0.02326378532190275, 1e-15);
  EXPECT_NEAR(prescribed.element_dissipation[B5], -2.1896, 5e-4);
  EXPECT_NEAR(negativeDissipation(prescribed)[B5], prescribed.element_dissipation[B5], 1e-12);
  // The trapezoid of the sampled powers (the old summary's figure, -2.18935 J) agrees with the quadrature.
  double trapezoid = 0.0;
  for (std::size_t k = 1; k < prescribed.samples.size(); ++k)
    trapezoid += 0.5 * (prescribed.samples[k].t - prescribed.samples[k - 1].t) *
                 (prescribed.samples[k].element_power[B5] + prescribed.samples[k - 1].element_power[B5]);
  EXPECT_NEAR(trapezoid, prescribed.element_dissipation[B5], 1e-3);
  std::printf("B5: Coulomb %.6g J dissipated (negative %.3g J), Prescribed %.6g J (trapezoid %.6g J); K3 sync %.6f s "
              "(Coulomb) and %.6f s (Prescribed)\n",
              coulomb.element_dissipation[B5], coulomb.element_negative_dissipation[B5], prescribed.element_dissipation[B5],
              trapezoid, coulomb.sync_times[0], prescribed.sync_times[0]);
}

TEST_F(SimulationFriction, TheDownshiftFlareEngagesAtSyncUnderBothLaws) {
  // 2→1 from the steady gear 2 at 6 km/h: K3 releases, B5 stays open while the engine flares
  // the input up, and engages with half its capacity where its slip reaches zero.
  const Shift& down = shift("2", "1");
  const int B5 = element("B5"), K3 = element("K3");
  const OperatingPoint op = steadyOperatingPoint(*powertrain, down.from, 6.0);
  const BuiltInShift built = builtInShift(*powertrain, down, op, ShiftProfileOptions{});
  ASSERT_EQ(built.kind, ShiftProfileKind::DownshiftFlare);
  ASSERT_EQ(built.setup.engage_at_sync.size(), 1u);
  EXPECT_EQ(built.setup.engage_at_sync[0].element, B5);
  const double engaged = 0.5 * powertrain->gearbox().elements[B5].capacity;
  EXPECT_EQ(std::abs(built.setup.engage_at_sync[0].torque), engaged);
  const int column = built.history.columnOf(B5);
  EXPECT_EQ(built.history.values.col(column).cwiseAbs().maxCoeff(), 0.0);  // open in the history

  SimulationOptions options;  // the CLI's defaults: RK4 at 1e-4 s for 1 s
  const SimulationResult coulomb = simulate(*powertrain, built.setup, built.history, options);
  ASSERT_EQ(coulomb.events.size(), 2u);
  EXPECT_EQ(coulomb.events[0].element, K3);
  EXPECT_EQ(coulomb.events[0].kind, FrictionEventKind::Breakaway);
  const FrictionEvent& sync = coulomb.events[1];
  EXPECT_EQ(sync.element, B5);
  EXPECT_EQ(sync.kind, FrictionEventKind::Stick);
  EXPECT_EQ(sync.capacity, engaged);
  EXPECT_LE(std::abs(sync.holding_torque), engaged);
  ASSERT_TRUE(coulomb.synchronised);
  EXPECT_EQ(coulomb.sync_times[0], sync.t);
  EXPECT_EQ(coulomb.phases.back().label, "gear 1");
  // The samples' controls are the columns as applied: B5's reads 0 before its sync, its
  // engagement torque after; with them the law holds at every sample.
  for (const SimulationSample& sample : coulomb.samples)
    EXPECT_EQ(std::abs(sample.controls[column]), sample.t < sync.t ? 0.0 : engaged) << "t = " << sample.t;
  const FrictionStats stats = checkCoulomb(*powertrain, built.history, built.setup, coulomb, options.stick_tolerance);
  EXPECT_GE(stats.worst_power, -1e-12);
  EXPECT_GE(stats.worst_negative, -1e-7);
  EXPECT_LE(stats.worst_hold, 0.0);
  EXPECT_LE(stats.worst_opposition, 1e-12);
  EXPECT_LE(stats.worst_balance, 1e-9);

  // Without the engagement (the history alone) B5 has no capacity at its sync: it slips on
  // through zero at the same instant, and the shift never completes.
  const SimulationResult open = simulate(*powertrain, shiftSetup(down, op), built.history, options);
  EXPECT_FALSE(open.synchronised);
  ASSERT_GE(open.events.size(), 2u);
  EXPECT_EQ(open.events[1].element, B5);
  EXPECT_EQ(open.events[1].kind, FrictionEventKind::Reversal);
  EXPECT_NEAR(open.events[1].t, sync.t, 1e-12);

  // An engagement below the holding torque at the sync: a reversal there, B5 slipping with
  // that capacity and braking the flare, never motoring.
  ShiftProfileOptions weak_profile;
  weak_profile.oncoming_torque = 0.5 * std::abs(sync.holding_torque);
  const BuiltInShift weak = builtInShift(*powertrain, down, op, weak_profile);
  const SimulationResult slipping = simulate(*powertrain, weak.setup, weak.history, options);
  ASSERT_GE(slipping.events.size(), 2u);
  EXPECT_EQ(slipping.events[1].element, B5);
  EXPECT_EQ(slipping.events[1].kind, FrictionEventKind::Reversal);
  EXPECT_NEAR(slipping.events[1].t, sync.t, 1e-12);
  EXPECT_EQ(slipping.events[1].capacity, weak_profile.oncoming_torque);
  EXPECT_GT(slipping.element_dissipation[B5], 0.0);
  EXPECT_GE(negativeDissipation(slipping).minCoeff(), -1e-9 * slipping.element_dissipation.maxCoeff());

  // Prescribed: K3's column as torques (its start reaction, released), B5 open until it locks
  // at its sync (an ideal engagement): the same flare to the same sync, no motoring, and B5's
  // locked reaction within its file capacity.
  options.friction = FrictionLaw::Prescribed;
  const SimulationResult prescribed = simulate(*powertrain, built.setup, built.history, options);
  ASSERT_TRUE(prescribed.synchronised);
  ASSERT_EQ(prescribed.events.size(), 1u);
  EXPECT_EQ(prescribed.events[0].element, B5);
  EXPECT_NEAR(prescribed.sync_times[0], coulomb.sync_times[0], 1e-6);
  EXPECT_GE(negativeDissipation(prescribed).minCoeff(), -1e-9 * prescribed.element_dissipation.maxCoeff());
  EXPECT_TRUE(prescribed.capacity_exceeded.empty());
  EXPECT_EQ(prescribed.phases.back().label, "gear 1");
  std::printf("2-1 flare: B5 sticks at %.6f s (Coulomb, hold %.3g N·m of %.0f N·m) and %.6f s (Prescribed); K3 "
              "dissipates %.4g J (Coulomb) and %.4g J (Prescribed); without the engagement B5 reverses at %.6f s; "
              "engaged with %.3g N·m it reverses and dissipates %.3g J\n",
              coulomb.sync_times[0], sync.holding_torque, engaged, prescribed.sync_times[0],
              coulomb.element_dissipation[K3], prescribed.element_dissipation[K3], open.events[1].t,
              weak_profile.oncoming_torque, slipping.element_dissipation[B5]);
}

TEST_F(SimulationFriction, EngagementsAtSyncAreChecked) {
  const Shift& down = shift("2", "1");
  const OperatingPoint op = steadyOperatingPoint(*powertrain, down.from, 6.0);
  const BuiltInShift built = builtInShift(*powertrain, down, op, ShiftProfileOptions{});
  SimulationOptions options;
  options.duration = 0.01;
  const int B5 = element("B5"), K3 = element("K3");
  auto rejected = [&](SimulationSetup setup, const ControlHistory& history) {
    EXPECT_THROW(simulate(*powertrain, setup, history, options), std::invalid_argument);
  };
  SimulationSetup setup = built.setup;
  setup.engage_at_sync = {{K3, 100.0}};  // an off-going element, not on-coming
  rejected(setup, built.history);
  setup.engage_at_sync = {{B5, 100.0}, {B5, 200.0}};
  rejected(setup, built.history);
  setup.engage_at_sync = {{B5, std::nan("")}};
  rejected(setup, built.history);
  ControlHistory without_b5;  // B5 slips without a column
  without_b5.elements = {K3};
  without_b5.times = {0.0};
  without_b5.values = Eigen::MatrixXd::Zero(1, 2);
  without_b5.values(0, 0) = op.fuel;
  rejected(built.setup, without_b5);
  EXPECT_NO_THROW(simulate(*powertrain, built.setup, built.history, options));
}

TEST_F(SimulationFriction, AnEngagementAtZeroSlipHoldsFromTheStart) {
  // B5 in the steady gear 1 is synchronised at t = 0: an engagement at sync applies from the
  // start, so B5 starts stuck with it; with its column alone (zero) it breaks away at once.
  GearOneWithB5 g = gearOneWithB5(*powertrain);
  const int B5 = element("B5");
  g.setup.lock_on_sync = {B5};
  const ControlHistory history = b5History(*powertrain, g.op.fuel, {0.0}, {0.0});
  SimulationOptions options;
  options.duration = 0.05;
  const SimulationResult open = simulate(*powertrain, g.setup, history, options);
  ASSERT_FALSE(open.events.empty());
  EXPECT_EQ(open.events[0].kind, FrictionEventKind::Breakaway);
  EXPECT_EQ(open.events[0].t, 0.0);
  g.setup.engage_at_sync = {{B5, 2.0 * std::abs(g.hold)}};
  const SimulationResult engaged = simulate(*powertrain, g.setup, history, options);
  EXPECT_TRUE(engaged.events.empty());
  ASSERT_TRUE(engaged.synchronised);
  EXPECT_EQ(engaged.sync_times[0], 0.0);
  EXPECT_EQ(engaged.phases.size(), 1u);
  for (const SimulationSample& s : engaged.samples) EXPECT_EQ(s.controls[1], 2.0 * std::abs(g.hold));
}

TEST_F(SimulationFriction, TooManyEventsWithinOneStepIsAnError) {
  // 2→3 from the steady gear 2 with both off-going capacities far below their holds: both
  // break away at t = 0, two events at the same instant.
  const Shift& up = shift("2", "3");
  const OperatingPoint op = steadyOperatingPoint(*powertrain, up.from, 6.0);
  ShiftProfileOptions profile;
  ControlHistory history = shiftProfile(*powertrain, up, op, profile);
  for (int r = 0; r < history.values.rows(); ++r)
    for (std::size_t k = 0; k < up.off_going.size(); ++k) history.values(r, 1 + static_cast<int>(k)) = 1.0;
  SimulationOptions options;
  options.duration = 0.01;
  const SimulationResult result = simulate(*powertrain, shiftSetup(up, op), history, options);
  ASSERT_GE(result.events.size(), 2u);
  EXPECT_EQ(result.events[0].t, 0.0);
  EXPECT_EQ(result.events[1].t, 0.0);
  options.max_events_per_step = 1;
  try {
    simulate(*powertrain, shiftSetup(up, op), history, options);
    ADD_FAILURE() << "expected the event cap to stop the run";
  } catch (const std::runtime_error& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("2 stick-slip events of "), std::string::npos) << message;
    EXPECT_NE(message.find("K3"), std::string::npos) << message;
    EXPECT_NE(message.find("B4"), std::string::npos) << message;
    EXPECT_NE(message.find("up to t = 0 s"), std::string::npos) << message;
  }
}

TEST_F(SimulationFriction, ALockedElementAboveItsFileCapacityIsFlagged) {
  const Shift& up = shift("1", "2");
  const OperatingPoint op = steadyOperatingPoint(*powertrain, up.from, 6.0);
  const ControlHistory history = shiftProfile(*powertrain, up, op, ShiftProfileOptions{});
  SimulationOptions options;
  options.duration = 0.1;
  const SimulationResult normal = simulate(*powertrain, shiftSetup(up, op), history, options);
  EXPECT_TRUE(normal.capacity_exceeded.empty());
  const int K1 = element("K1");
  // A copy of the powertrain whose K1 (engaged in both gears) is rated below its steady reaction.
  Powertrain weak = *powertrain;
  Gearbox box = weak.gearbox();
  box.elements[K1].capacity = 0.9 * normal.peak_locked_torque[K1];
  weak.setGearbox(box);
  const SimulationResult flagged = simulate(weak, shiftSetup(up, op), history, options);
  EXPECT_EQ(flagged.capacity_exceeded, std::vector<int>{K1});
  EXPECT_NEAR(flagged.peak_locked_torque[K1], normal.peak_locked_torque[K1], 1e-9 * normal.peak_locked_torque[K1]);
  double peak = 0.0;
  for (const SimulationSample& s : normal.samples) peak = std::max(peak, std::abs(s.element_torques[K1]));
  EXPECT_EQ(normal.peak_locked_torque[K1], peak);
}

TEST_F(SimulationFriction, TheStepAllocatesNothingButTheSamples) {
  // Gear 1 with B5 stuck under a constant capacity above its hold: every step evaluates the
  // breakaway watch. Twice the steps may only add the second half's samples: six vectors
  // each (body speeds, controls, element torques, slips, powers and capacities; a run under
  // torque control has no pressures), what PowertrainDynamics::storedEnergy allocates (counted
  // here), and the sample vector's growth.
  const GearOneWithB5 g = gearOneWithB5(*powertrain);
  const ControlHistory history = b5History(*powertrain, g.op.fuel, {0.0}, {2.0 * std::abs(g.hold)});
  auto allocations = [&](double duration) {
    SimulationOptions options;
    options.duration = duration;
    const long before = testing::heapAllocations();
    const SimulationResult result = simulate(*powertrain, g.setup, history, options);
    const long count = testing::heapAllocations() - before;
    EXPECT_TRUE(result.events.empty());
    EXPECT_EQ(result.steps, static_cast<int>(std::lround(duration / options.step)));
    return count;
  };
  ASSERT_TRUE(testing::allocationCounterWorks());
  const PowertrainDynamics model(*powertrain, g.setup.locked, {});
  const Eigen::VectorXd x = model.stateFromBodySpeeds(g.op.engine_speed, g.op.body_speeds, g.op.torsion, g.op.wheel_speed);
  const long before_energy = testing::heapAllocations();
  const double energy = model.storedEnergy(x);
  const long per_sample = 6 + (testing::heapAllocations() - before_energy);
  EXPECT_GT(energy, 0.0);
  const long short_run = allocations(0.1), long_run = allocations(0.2);
  std::printf("allocations: %ld for 1000 steps, %ld for 2000 steps; %ld per recorded sample\n", short_run, long_run,
              per_sample);
  EXPECT_GE(long_run - short_run, per_sample * 1000);
  EXPECT_LE(long_run - short_run, per_sample * 1000 + 2);
}

}  // namespace
}  // namespace atshift
