#pragma once
// Under which control a shift is solved (docs/model.md §19): torque control, the paper's, where
// the shift elements' torques are the controls; or pressure control, where each acting element's
// hydraulic actuator is commanded and the shift has fill, torque and inertia phases. Auto decides
// from the gearbox: pressure control where it declares actuators.
#include "atshift/gearbox/gear_table.hpp"
#include "atshift/gearbox/gearbox.hpp"

namespace atshift {

enum class ShiftControl { Auto, Torque, Pressure };
const char* toString(ShiftControl control);  ///< "auto", "torque", "pressure"

/// The control `shift` of `box` runs under when `asked` is requested: Torque and Pressure as asked,
/// Auto as Pressure where any element of the gearbox has an actuator and Torque otherwise.
/// ShiftRequestError (item "actuators") when pressure control is asked for, or follows from Auto,
/// and an off-going or on-coming element of the shift has no actuator.
ShiftControl resolveControl(const Gearbox& box, const Shift& shift, ShiftControl asked);

}  // namespace atshift
