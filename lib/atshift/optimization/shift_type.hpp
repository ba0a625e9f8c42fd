#pragma once
// The kind of a shift, as calibration engineers sort them: power-on or power-off (whether the
// engine drives at the start, ShiftProblem::powerOn), up or down (by the ratios). Skip shifts are
// any of the four (Shift::skip).

namespace atshift {

enum class ShiftType { PowerOnUpshift, PowerOnDownshift, PowerOffUpshift, PowerOffDownshift };

inline ShiftType shiftType(bool power_on, bool upshift) {
  return power_on ? (upshift ? ShiftType::PowerOnUpshift : ShiftType::PowerOnDownshift)
                  : (upshift ? ShiftType::PowerOffUpshift : ShiftType::PowerOffDownshift);
}
/// "power-on upshift", "power-on downshift", "power-off upshift", "power-off downshift"
const char* toString(ShiftType type);

}  // namespace atshift
