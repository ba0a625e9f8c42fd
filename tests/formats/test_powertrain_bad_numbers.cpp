// Bad numbers in powertrain files, table-driven from the reference powertrain
// (gearboxes/a40g-hauler.yaml): every numeric field (engine, converter tables, driveline,
// vehicle, scenario speeds), written in turn as NaN, infinity, an overflowing literal, 1e30
// and -1e30, is an InputError at that field's line, naming that field, and saying what was
// expected. Also exercises parsePowertrain(text, label, base_dir).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>

#include "atshift/core/input_error.hpp"
#include "atshift/formats/powertrain_loader.hpp"
#include "support/numeric_fields.hpp"
#include "support/test_paths.hpp"

namespace atshift {
namespace {

std::vector<testing::NumericField> powertrainNumbers(const std::string& text) {
  // A scenario's shift holds gear names ("1", "2"), not numbers.
  return testing::numericFields(text, [](const std::string& item) {
    return item.rfind("scenarios[", 0) == 0 && item.find(".shift") != std::string::npos;
  });
}

TEST(PowertrainBadNumbers, ParsePowertrainResolvesTheGearboxAgainstBaseDir) {
  const std::string text = testing::readText(testing::referencePowertrain());
  const Powertrain pt = parsePowertrain(text, "in memory", ATSHIFT_GEARBOX_DIR);
  EXPECT_EQ(pt.source_file, "in memory");
  EXPECT_TRUE(std::filesystem::equivalent(pt.gearbox_file, testing::referenceGearbox()));
  EXPECT_EQ(pt.gearbox().numGears(), 9);
  try {
    parsePowertrain(text, "in memory", "/nonexistent-dir");
    FAIL() << "found a gearbox in a missing directory";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "in memory");
    EXPECT_EQ(e.item(), "gearbox");
  }
}

TEST(PowertrainBadNumbers, EveryNumericFieldRejectsNanInfinityAndAbsurdValues) {
  const std::string text = testing::readText(testing::referencePowertrain());
  const std::vector<testing::NumericField> fields = powertrainNumbers(text);
  std::vector<std::string> items;
  for (const testing::NumericField& f : fields) items.push_back(f.item);
  for (const char* expected :
       {"engine.cylinders", "engine.indicated_efficiency", "engine.heating_value", "engine.inertia", "engine.friction[0]",
        "engine.friction[2]", "engine.fuel_max", "engine.speed_range_rpm[0]", "engine.speed_range_rpm[1]",
        "engine.max_torque.rpm[0]", "engine.max_torque.torque[10]", "torque_converter.pump_inertia",
        "torque_converter.mp1000.phi[5]", "torque_converter.mp1000.torque[26]", "torque_converter.torque_ratio.phi[0]",
        "torque_converter.torque_ratio.xi[3]", "driveline.final_drive", "driveline.shaft_stiffness",
        "driveline.shaft_damping", "vehicle.mass", "vehicle.wheel_radius", "vehicle.wheel_inertia", "vehicle.frontal_area",
        "vehicle.drag_coefficient", "vehicle.rolling_resistance", "vehicle.air_density", "vehicle.gravity",
        "scenarios[0].speed_kmh", "scenarios[1].speed_kmh"})
    EXPECT_NE(std::find(items.begin(), items.end(), expected), items.end()) << expected;
  EXPECT_EQ(std::count_if(items.begin(), items.end(), [](const std::string& i) { return i.find("shift") != std::string::npos; }), 0);

  int cases = 0;
  for (const testing::NumericField& field : fields) {
    for (const std::string& bad : testing::universallyBadNumbers()) {
      ++cases;
      testing::expectBadNumberRejected(text, field, bad, [&](const std::string& bad_text) { parsePowertrain(bad_text, "bad.yaml", ATSHIFT_GEARBOX_DIR); });
    }
  }
  EXPECT_GE(cases, 1000);
}

}  // namespace
}  // namespace atshift
