#include <gtest/gtest.h>

#include <cstdio>

#include "atshift/formats/powertrain_loader.hpp"
#include "atshift/optimization/staged_shift_solver.hpp"
#include "support/test_paths.hpp"

namespace atshift {
namespace {

const Powertrain& car() {
  static const Powertrain pt = loadPowertrain(std::string(ATSHIFT_GEARBOX_DIR) + "/passenger-car-8hp70.yaml");
  return pt;
}

TEST(StagedShiftExplore, DISABLED_Run) {
  const Powertrain pt = std::getenv("PT") ? loadPowertrain(std::getenv("PT")) : car();
  const char* from = std::getenv("FROM");
  const char* to = std::getenv("TO");
  const double speed = std::atof(std::getenv("SPEED"));
  const Shift& shift = *pt.gearTable().findShift(pt.gearbox(), from, to);
  std::optional<double> pedal;
  if (std::getenv("PEDAL")) pedal = std::atof(std::getenv("PEDAL"));
  const ShiftProblem whole(pt, shift, speed, 0.0, pedal);
  const int i = intermediateGear(pt, shift);
  std::printf("intermediate %d\n", i);
  ASSERT_GE(i, 0);
  const StagedShiftProblem staged(whole, i);
  ShiftSolveOptions options;
  const ShiftSolution s = minTimeInStages(staged, options);
  std::printf("%s status %s T %.6g switch %.6g iters %d attempts %d cpu %.3g replay err %.3g neg %s msg %s\n",
              staged.label().c_str(), s.statusName().c_str(), s.duration, s.stages.switch_time, s.total_iterations,
              s.attempts, s.total_cpu_time, s.replay_state_error, s.replay_message.c_str(), s.message.c_str());
  for (std::size_t k = 0; k < s.dissipated_energy.size(); ++k)
    std::printf("  E %g  neg %g\n", s.dissipated_energy[k], s.replay_negative_dissipation[k]);
  if (std::getenv("ONE")) {
    const ShiftSolution one = ShiftOptimizer(whole, options).minTime();
    std::printf("one phase: %s T %.6g iters %d cpu %.3g msg %s\n", one.statusName().c_str(), one.duration,
                one.total_iterations, one.total_cpu_time, one.message.c_str());
  }
}

}  // namespace
}  // namespace atshift
