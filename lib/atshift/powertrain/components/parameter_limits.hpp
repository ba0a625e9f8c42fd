#pragma once
// The ranges a powertrain parameter must lie in to be accepted (docs/formats.md
// §3.2–§3.7). One table serves both the file loader (which reports an InputError at the
// offending line) and the model constructors (which throw std::invalid_argument for
// parameters built in code), so the two can never disagree.
//
// Lower bounds are physics (a mass is positive, an efficiency is in (0, 1]). Upper bounds
// are sanity limits: generous enough for any road or off-road vehicle this framework is for,
// tight enough that a unit slip (g for kg, mm for m) or a pasted 1e30 is caught at load
// time instead of as a solver failure. Each states its reason.

#include <limits>
#include <string>

#include "atshift/core/format_number.hpp"

namespace atshift {

struct ParameterLimit {
  const char* quantity;    ///< what it is, in words ("vehicle mass")
  const char* unit;        ///< its unit as written in messages ("kg"), may be empty
  double lower;
  bool lower_inclusive;    ///< false: value must be > lower
  double upper;            ///< always inclusive
  const char* upper_reason;
};

/// Why `value` is outside `limit` (naming the quantity, the range and the value), or an
/// empty string when it is inside. NaN is always outside.
std::string checkLimit(double value, const ParameterLimit& limit);

/// Throws std::invalid_argument("ITEM: reason") when `value` is outside `limit`; for
/// parameters built in code (files are checked by the loader, with lines).
void requireWithinLimit(double value, const ParameterLimit& limit, const char* item);

namespace limits {

// Engine.
inline constexpr long kMaxCylinders = 32;  // largest production piston engines: 24 to 20 cylinders
inline constexpr ParameterLimit kIndicatedEfficiency{
    "indicated efficiency", "", 0.0, false, 1.0, "an efficiency cannot exceed 1"};
inline constexpr ParameterLimit kHeatingValue{
    "fuel lower heating value", "J/kg", 0.0, false, 1.5e8,
    "hydrogen, the highest of any fuel, has 1.2e8 J/kg (diesel 4.3e7)"};
inline constexpr ParameterLimit kEngineInertia{
    "engine inertia", "kg*m^2", 0.0, false, 1.0e4,
    "vehicle engines are 0.1 to 10 kg*m^2; 1e4 is a ship's engine"};
inline constexpr ParameterLimit kFrictionCoefficient{
    "friction coefficient", "", 0.0, true, 1.0e5,
    "engine friction is a few hundred N*m; a larger coefficient is a unit error"};
inline constexpr ParameterLimit kFuelMax{
    "fuel mass limit (per cycle and cylinder)", "mg", 0.0, false, 1.0e4,
    "a 16 l truck diesel injects about 300 mg; 1e4 mg is a marine engine"};
inline constexpr ParameterLimit kEngineSpeedRpm{
    "engine speed", "rpm", 0.0, false, 2.0e4, "road and off-road engines run below 2e4 rpm"};
inline constexpr ParameterLimit kTableSpeedRpm{
    "engine speed", "rpm", 0.0, true, 2.0e4, "road and off-road engines run below 2e4 rpm"};
inline constexpr ParameterLimit kFullLoadTorque{
    "full-load torque", "N*m", 0.0, true, 1.0e5,
    "the largest truck and locomotive engines give under 1e4 N*m"};

// Torque converter.
inline constexpr ParameterLimit kPumpInertia{
    "pump inertia", "kg*m^2", 0.0, true, 1.0e3,
    "heavy-duty converter pumps are about 1 kg*m^2 (0 is allowed: lumped into the engine)"};
inline constexpr ParameterLimit kSpeedRatio{
    "converter speed ratio phi", "", -10.0, true, 10.0,
    "converter tables span phi of about 0 to 1.5"};
inline constexpr ParameterLimit kMp1000Torque{
    "pump torque at 1000 rpm", "N*m", -1.0e5, true, 1.0e5,
    "heavy-duty converters absorb about 1e3 N*m at 1000 rpm"};
inline constexpr ParameterLimit kTorqueRatio{
    "converter torque ratio xi", "", 0.0, false, 10.0,
    "stall torque ratios are 1.5 to 5"};

// Driveline.
inline constexpr ParameterLimit kFinalDrive{
    "final-drive ratio", "", 0.0, false, 1.0e3,
    "axle and hub reductions together stay below about 100"};
inline constexpr ParameterLimit kShaftStiffness{
    "drive-shaft stiffness", "N*m/rad", 0.0, false, 1.0e10,
    "vehicle drive shafts are 1e4 to 1e7 N*m/rad"};
inline constexpr ParameterLimit kShaftDamping{
    "drive-shaft damping", "N*m*s/rad", 0.0, true, 1.0e9,
    "vehicle drive shafts are well below 1e6 N*m*s/rad"};
inline constexpr ParameterLimit kShaftTorqueLimit{
    "drive-shaft torque limit", "N*m", 0.0, false, 1.0e8,
    "the largest mining trucks' wheels carry about 1e6 N*m"};
// Gearsets (the gearbox file's optional tooth_force_limit).
inline constexpr ParameterLimit kToothForceLimit{
    "tooth-force limit", "", 0.0, false, 1.0e9,
    "the tangential force of the largest planetary meshes is about 1e7 N"};

// Vehicle.
inline constexpr ParameterLimit kVehicleMass{
    "vehicle mass", "kg", 0.0, false, 1.0e6,
    "the heaviest loaded mining trucks weigh about 6e5 kg"};
inline constexpr ParameterLimit kWheelRadius{
    "wheel radius", "m", 0.0, false, 5.0, "the largest mining-truck tyres have a 2 m radius"};
inline constexpr ParameterLimit kWheelInertia{
    "wheel inertia", "kg*m^2", 0.0, true, 1.0e6,
    "all wheels of a mining truck together are about 1e5 kg*m^2"};
inline constexpr ParameterLimit kFrontalArea{
    "frontal area", "m^2", 0.0, false, 100.0, "the largest mining trucks have about 60 m^2"};
inline constexpr ParameterLimit kDragCoefficient{
    "drag coefficient", "", 0.0, false, 3.0, "bluff bodies have c_d of about 1 to 1.3"};
inline constexpr ParameterLimit kRollingResistance{
    "rolling-resistance coefficient", "", 0.0, true, 1.0,
    "deep sand is about 0.3; 1 would need the whole weight to roll"};
inline constexpr ParameterLimit kAirDensity{
    "air density", "kg/m^3", 0.0, false, 10.0, "air at sea level is 1.2 kg/m^3"};
inline constexpr ParameterLimit kGravity{
    "gravitational acceleration", "m/s^2", 0.0, false, 30.0,
    "9.81 on Earth, 24.8 on Jupiter's cloud tops"};

// Shift-element actuators (gearbox files, docs/formats.md §2.4). Wet multi-plate clutches of
// automatic transmissions run at line pressures of 1 to 3 MPa; the bounds catch bar or kPa
// written for Pa, and mm for m (whence the floors of 1 mm and 10 mm² on the pack's size).
inline constexpr ParameterLimit kPistonArea{
    "piston area", "m^2", 1.0e-5, true, 1.0,
    "passenger-car pistons are about 0.005 m^2, heavy-duty ones about 0.03 m^2"};
inline constexpr long kMaxFrictionSurfaces = 64;  // heavy-duty packs have up to about 30 interfaces
/// Why `n` friction surfaces is not a pack, or "" when it is (whole numbers from 1 to kMaxFrictionSurfaces).
inline std::string frictionSurfacesProblem(long n) {
  if (n >= 1 && n <= kMaxFrictionSurfaces) return std::string();
  return "expected a number of friction surfaces from 1 to " + std::to_string(kMaxFrictionSurfaces) + ", got " +
         std::to_string(n);
}
inline constexpr ParameterLimit kMeanRadius{
    "mean friction radius", "m", 1.0e-3, true, 1.0,
    "clutch packs of vehicle transmissions have mean radii of 0.05 to 0.25 m"};
inline constexpr ParameterLimit kReturnSpringPressure{
    "return-spring pressure", "Pa", 0.0, false, 1.0e7,
    "return springs hold off 0.5 to 3 bar (5e4 to 3e5 Pa); 1e7 Pa is 100 bar"};
inline constexpr ParameterLimit kMaxPressure{
    "maximum pressure", "Pa", 0.0, false, 1.0e8,
    "transmission line pressures are 1e6 to 3e6 Pa; 1e8 Pa (1000 bar) is a unit error"};
inline constexpr ParameterLimit kPressureTimeConstant{
    "pressure time constant", "s", 0.0, false, 10.0,
    "solenoid-valve pressure loops respond in 0.01 to 0.1 s"};
inline constexpr ParameterLimit kFillTime{
    "fill time", "s", 0.0, true, 10.0, "clutch fills take 0.05 to 0.5 s (0: a pack kept at its kiss point)"};
inline constexpr ParameterLimit kSlipSpeed{
    "slip speed", "rad/s", 0.0, true, 1.0e4,
    "no element of a vehicle transmission slips faster than about 2000 rad/s"};
inline constexpr ParameterLimit kClutchFrictionCoefficient{
    "friction coefficient mu", "", 0.0, false, 1.0,
    "wet paper-based linings in transmission fluid have mu of 0.08 to 0.16"};

// Scenarios.
inline constexpr ParameterLimit kScenarioSpeedKmh{
    "scenario vehicle speed", "km/h", 0.0, false, 500.0,
    "no vehicle with an automatic transmission drives faster"};
inline constexpr ParameterLimit kGradePercent{
    "road grade", "%", -40.0, true, 40.0,
    "40 % (22 degrees) is beyond the steepest public roads (about 35 %) and any haul ramp (about 10 %)"};
/// The pedal position of a shift scenario or --pedal: the fraction of fuel_max demanded.
inline constexpr ParameterLimit kPedal{"pedal position", "", 0.0, true, 1.0, "1 is the pedal fully down"};

}  // namespace limits
}  // namespace atshift
