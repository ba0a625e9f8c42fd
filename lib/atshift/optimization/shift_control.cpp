#include "atshift/optimization/shift_control.hpp"

#include <vector>

#include "atshift/optimization/shift_request_error.hpp"

namespace atshift {

const char* toString(ShiftControl control) {
  switch (control) {
    case ShiftControl::Auto: return "auto";
    case ShiftControl::Torque: return "torque";
    case ShiftControl::Pressure: return "pressure";
  }
  return "?";
}

ShiftControl resolveControl(const Gearbox& box, const Shift& shift, ShiftControl asked) {
  if (asked == ShiftControl::Torque) return ShiftControl::Torque;
  bool any = false;
  for (const ShiftElement& e : box.elements) any = any || e.actuator.has_value();
  if (asked == ShiftControl::Auto && !any) return ShiftControl::Torque;
  std::vector<int> acting = shift.off_going;
  acting.insert(acting.end(), shift.on_coming.begin(), shift.on_coming.end());
  for (int e : acting)
    if (!box.elements[e].actuator)
      throw ShiftRequestError("actuators", "shift " + box.gears[shift.from].name + "-" + box.gears[shift.to].name +
                                               ": shift element " + box.elements[e].name + " has no actuator in gearbox '" +
                                               box.name +
                                               "', so the shift cannot run under pressure control; give it one or solve it "
                                               "under torque control");
  return ShiftControl::Pressure;
}

}  // namespace atshift
