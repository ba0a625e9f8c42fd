// Powertrain loader (docs/formats.md §3): the reference powertrain loads with every
// value in place; every file in tests/data/malformed_powertrain/ has exactly one defect and
// loading it throws an InputError naming the file, the exact line, the item and the reason.

#include "atshift/formats/powertrain_loader.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>
#include <string>

#include "atshift/core/input_error.hpp"
#include "atshift/numerics/units.hpp"
#include "support/malformed_file.hpp"
#include "support/test_paths.hpp"

namespace atshift {
namespace {

namespace fs = std::filesystem;

std::string readText(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

TEST(PowertrainLoader, LoadsTheReferencePowertrain) {
  const std::string path = testing::referencePowertrain();
  const Powertrain pt = loadPowertrain(path);
  EXPECT_EQ(pt.name, "A40G-class hauler, 9-speed AT");
  EXPECT_EQ(pt.source_file, path);
  // The gearbox path is resolved relative to the powertrain file.
  EXPECT_TRUE(fs::equivalent(pt.gearbox_file, testing::referenceGearbox()));
  EXPECT_EQ(pt.gearbox().numGears(), 9);
  EXPECT_EQ(pt.gearbox().gears[0].name, "1");

  const EngineParameters& e = pt.engine.parameters();
  EXPECT_EQ(e.cylinders, 6);
  EXPECT_DOUBLE_EQ(e.indicated_efficiency, 0.45);
  EXPECT_DOUBLE_EQ(e.heating_value, 42.9e6);
  EXPECT_DOUBLE_EQ(e.inertia, 3.5);
  EXPECT_DOUBLE_EQ(e.friction[0], 1.0e-3);
  EXPECT_DOUBLE_EQ(e.friction[1], 0.15);
  EXPECT_DOUBLE_EQ(e.friction[2], 90.0);
  EXPECT_DOUBLE_EQ(e.fuel_max, 300.0);
  EXPECT_DOUBLE_EQ(e.speed_min_rpm, 600.0);
  EXPECT_DOUBLE_EQ(e.speed_max_rpm, 2100.0);
  ASSERT_EQ(e.max_torque_rpm.size(), 11u);
  EXPECT_NEAR(pt.engine.maxNetTorque(1000.0 * kRpmToRadPerSecond).value, 2525.0, 1e-9);

  EXPECT_DOUBLE_EQ(pt.torque_converter.pumpInertia(), 1.2);
  EXPECT_EQ(pt.torque_converter.mp1000().size(), 27u);
  EXPECT_EQ(pt.torque_converter.torqueRatio().size(), 27u);
  EXPECT_DOUBLE_EQ(pt.torque_converter.mp1000().value(0.0), 900.0);
  EXPECT_DOUBLE_EQ(pt.torque_converter.torqueRatio().value(0.0), 2.1);
  EXPECT_NEAR(pt.torque_converter.phiMax(), 1.3, 1e-12);

  EXPECT_DOUBLE_EQ(pt.driveline.finalDrive(), 20.0);
  EXPECT_DOUBLE_EQ(pt.driveline.stiffness(), 1.2e6);
  EXPECT_DOUBLE_EQ(pt.driveline.damping(), 2.0e4);

  const VehicleParameters& v = pt.vehicle.parameters();
  EXPECT_DOUBLE_EQ(v.mass, 70000.0);
  EXPECT_DOUBLE_EQ(v.wheel_radius, 0.85);
  EXPECT_DOUBLE_EQ(v.wheel_inertia, 1500.0);
  EXPECT_DOUBLE_EQ(v.frontal_area, 11.0);
  EXPECT_DOUBLE_EQ(v.drag_coefficient, 0.7);
  EXPECT_DOUBLE_EQ(v.rolling_resistance, 0.03);
  EXPECT_DOUBLE_EQ(v.air_density, 1.2);
  EXPECT_DOUBLE_EQ(v.gravity, 9.81);

  ASSERT_EQ(pt.scenarios.size(), 2u);
  EXPECT_EQ(pt.scenarios[0].from_gear, "1");
  EXPECT_EQ(pt.scenarios[0].to_gear, "2");
  EXPECT_EQ(pt.scenarios[0].from_index, 0);
  EXPECT_EQ(pt.scenarios[0].to_index, 1);
  EXPECT_DOUBLE_EQ(pt.scenarios[0].speed_kmh, 6.0);
  EXPECT_DOUBLE_EQ(pt.scenarios[0].grade_percent, 0.0);  // level road: no grade_percent key
  EXPECT_EQ(pt.scenarios[1].from_gear, "4");
  EXPECT_EQ(pt.scenarios[1].to_gear, "5");
  EXPECT_EQ(pt.scenarios[1].from_index, 3);
  EXPECT_EQ(pt.scenarios[1].to_index, 4);
  EXPECT_DOUBLE_EQ(pt.scenarios[1].speed_kmh, 15.0);
  // Lines of the scenarios in the file (the reference file's last two lines).
  const std::string text = readText(path);
  const int lines = static_cast<int>(std::count(text.begin(), text.end(), '\n'));
  EXPECT_EQ(pt.scenarios[0].line, lines - 1);
  EXPECT_EQ(pt.scenarios[1].line, lines);
}

TEST(PowertrainLoader, TheReferenceFileIsTheSpecExample) {
  // gearboxes/a40g-hauler.yaml is a copy of the spec's example; they must not drift apart.
  const std::string spec = std::string(ATSHIFT_GEARBOX_DIR) + "/../../shared/spec/examples/a40g-hauler.yaml";
  if (!fs::exists(spec)) GTEST_SKIP() << "spec examples not beside the repository";
  EXPECT_EQ(readText(testing::referencePowertrain()), readText(spec));
}

TEST(PowertrainLoader, ResolvesTheGearboxRelativeToThePowertrainFileNotTheWorkingDirectory) {
  const fs::path dir = fs::temp_directory_path() / ("atshift_pt_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "boxes");
  fs::copy_file(testing::referenceGearbox(), dir / "boxes" / "box.yaml");
  std::string text = readText(testing::referencePowertrain());
  const std::string from = "gearbox: nezhadali2015-9speed.yaml";
  ASSERT_NE(text.find(from), std::string::npos);
  text.replace(text.find(from), from.size(), "gearbox: boxes/box.yaml");
  std::ofstream(dir / "pt.yaml") << text;
  const fs::path cwd = fs::current_path();
  fs::current_path(fs::temp_directory_path());
  const Powertrain pt = loadPowertrain((dir / "pt.yaml").string());
  fs::current_path(cwd);
  EXPECT_TRUE(fs::equivalent(pt.gearbox_file, dir / "boxes" / "box.yaml"));
  EXPECT_EQ(pt.gearbox().numGears(), 9);
  // An absolute path is taken as it is.
  const std::string absolute = "gearbox: " + fs::absolute(testing::referenceGearbox()).string();
  text.replace(text.find("gearbox: boxes/box.yaml"), std::string("gearbox: boxes/box.yaml").size(), absolute);
  std::ofstream(dir / "pt_abs.yaml") << text;
  EXPECT_EQ(loadPowertrain((dir / "pt_abs.yaml").string()).gearbox().numGears(), 9);
  fs::remove_all(dir);
}

TEST(PowertrainLoader, AnInvalidGearboxIsReportedInTheGearboxFile) {
  const std::string path = testing::dataPath("powertrain/broken_gearbox.yaml");
  try {
    loadPowertrain(path);
    FAIL() << "loaded a powertrain whose gearbox is over-constrained";
  } catch (const InputError& e) {
    EXPECT_EQ(fs::path(e.file()).filename(), "over_constrained_gear.yaml") << e.what();
    EXPECT_EQ(e.item(), "gears.8") << e.what();
    EXPECT_NE(std::string(e.what()).find("over-constrained"), std::string::npos) << e.what();
  }
}

TEST(PowertrainLoader, AMissingPowertrainFileIsAnInputError) {
  EXPECT_THROW(loadPowertrain(testing::dataPath("powertrain/no-such-file.yaml")), InputError);
}

using testing::MalformedCase;

// One row per file; each file's first line says what its defect is, and the line the error
// is reported at carries the comment "# <- defect". (A missing key is reported at the first
// line of the section that lacks it, a missing section at the start of the document.)
const MalformedCase kMalformed[] = {
    {"unknown_vehicle_key.yaml", 37, "vehicle.tyre_pressure", "unknown key 'tyre_pressure', expected one of: mass, wheel_radius", ""},
    {"unknown_top_level_key.yaml", 37, "transmission_oil", "unknown key 'transmission_oil', expected one of: format, name, gearbox", ""},
    {"unknown_scenario_key.yaml", 39, "scenarios[1].grade", "unknown key 'grade', expected one of: shift, speed_kmh, grade_percent", ""},
    {"steep_scenario_grade.yaml", 39, "scenarios[1].grade_percent", "road grade 45 % is absurd (above the upper limit 40 %", ""},
    {"negative_scenario_grade.yaml", 39, "scenarios[1].grade_percent", "expected a road grade >= -40 %, got -41", ""},
    {"missing_key.yaml", 25, "driveline.shaft_damping", "missing required key 'shaft_damping'", ""},
    {"missing_section.yaml", 2, "torque_converter", "missing required key 'torque_converter'", ""},
    {"wrong_format_version.yaml", 2, "format", "unsupported format 'atshift-powertrain/2': expected atshift-powertrain/1", ""},
    {"gearbox_format.yaml", 2, "format", "unsupported format 'atshift-gearbox/1': expected atshift-powertrain/1", "this is a gearbox file"},
    {"non_increasing_table.yaml", 19, "torque_converter.mp1000.phi[10]",
     "abscissae must be strictly increasing, but entry 10 (0.45) is not greater than entry 9 (0.45)", ""},
    {"mismatched_table_lengths.yaml", 23, "torque_converter.torque_ratio.xi",
     "'phi' and 'xi' must have the same length, got 27 phi and 26 xi entries", ""},
    {"one_point_table.yaml", 14, "engine.max_torque.rpm", "expected at least 2 points, got 1", ""},
    {"table_not_covering_speed_range.yaml", 14, "engine.max_torque",
     "the full-load table spans 700 to 2200 rpm but must cover the engine speed range 600 to 2100 rpm", ""},
    {"negative_mass.yaml", 29, "vehicle.mass", "expected a positive vehicle mass in kg, got -70000", ""},
    {"absurd_mass.yaml", 29, "vehicle.mass", "vehicle mass 1e+30 kg is absurd (above the upper limit 1000000 kg", ""},
    {"absurd_engine_inertia.yaml", 9, "engine.inertia", "engine inertia 1e+30 kg*m^2 is absurd (above the upper limit 10000 kg*m^2", ""},
    {"nan_stiffness.yaml", 26, "driveline.shaft_stiffness", "expected a finite number, got '.nan'", ""},
    {"non_numeric_value.yaml", 32, "vehicle.frontal_area", "expected a number, got 'large'", ""},
    {"zero_wheel_radius.yaml", 30, "vehicle.wheel_radius", "expected a positive wheel radius in m, got 0", ""},
    {"efficiency_above_one.yaml", 7, "engine.indicated_efficiency",
     "indicated efficiency 1.2 is absurd (above the upper limit 1: an efficiency cannot exceed 1)", ""},
    {"zero_fuel_max.yaml", 11, "engine.fuel_max", "expected a positive fuel mass limit (per cycle and cylinder) in mg, got 0", ""},
    {"fractional_cylinders.yaml", 6, "engine.cylinders", "expected a whole number, got '6.5'", ""},
    {"friction_two_coefficients.yaml", 10, "engine.friction", "expected exactly 3 entries [c_f1, c_f2, c_f3]", "got 2"},
    {"negative_friction.yaml", 10, "engine.friction[1]", "expected a non-negative friction coefficient, got -0.15", ""},
    {"reversed_speed_range.yaml", 12, "engine.speed_range_rpm", "expected [lowest, highest] with lowest < highest, got [2100, 600]", ""},
    {"negative_torque_ratio.yaml", 23, "torque_converter.torque_ratio.xi[1]", "expected a positive converter torque ratio xi, got -2.0353", ""},
    {"negative_damping.yaml", 27, "driveline.shaft_damping", "expected a non-negative drive-shaft damping in N*m*s/rad, got -20000", ""},
    {"duplicate_key.yaml", 31, "vehicle.mass", "duplicate key (first given on line 29)", ""},
    {"section_not_a_map.yaml", 28, "vehicle", "expected a mapping of keys to values", ""},
    {"missing_gearbox_file.yaml", 4, "gearbox", "gearbox file 'no-such-gearbox.yaml' not found", "relative to this powertrain file"},
    {"unknown_gear.yaml", 39, "scenarios[1].shift[1]", "unknown gear '10'", "has gears 1, 2, 3, 4, 5, 6, 7, 8, 9"},
    {"pedal_out_of_range.yaml", 38, "scenarios[0].pedal", "pedal position 1.5 is absurd (above the upper limit 1", ""},
    {"reverse_gear_scenario.yaml", 39, "scenarios[1].shift[1]", "[8, R] is not a shift: gear 'R' is a reverse gear (ratio -2.17", ""},
    {"same_gear_scenario.yaml", 39, "scenarios[1].shift[1]", "a shift needs two different gears, got '4' twice", ""},
    {"zero_scenario_speed.yaml", 38, "scenarios[0].speed_kmh", "expected a positive scenario vehicle speed in km/h, got 0", ""},
    {"scenario_three_gears.yaml", 38, "scenarios[0].shift", "expected exactly 2 entries [from gear, to gear], got 3", ""},
    {"yaml_syntax_error.yaml", 13, "", "YAML syntax error: end of sequence flow not found", ""},
};

std::string malformedPath(const std::string& file) { return testing::dataPath("malformed_powertrain/" + file); }

class MalformedPowertrain : public ::testing::TestWithParam<MalformedCase> {};

TEST(PowertrainLoader, AScenarioMayGiveItsRoadGrade) {
  std::string text = readText(testing::referencePowertrain());
  const std::string from = "  - {shift: [4, 5], speed_kmh: 15}";
  ASSERT_NE(text.find(from), std::string::npos);
  text.replace(text.find(from), from.size(), "  - {shift: [4, 5], speed_kmh: 15, grade_percent: -7.5}");
  const Powertrain pt = parsePowertrain(text, "graded.yaml", ATSHIFT_GEARBOX_DIR);
  ASSERT_EQ(pt.scenarios.size(), 2u);
  EXPECT_DOUBLE_EQ(pt.scenarios[0].grade_percent, 0.0);
  EXPECT_DOUBLE_EQ(pt.scenarios[1].grade_percent, -7.5);
}

TEST(PowertrainLoader, AScenarioMayBeAnyDirectShiftAndGiveAPedalPosition) {
  std::string text = readText(testing::referencePowertrain());
  const std::string from = "  - {shift: [4, 5], speed_kmh: 15}";
  ASSERT_NE(text.find(from), std::string::npos);
  text.replace(text.find(from), from.size(),
               "  - {shift: [2, 1], speed_kmh: 6, pedal: 1}\n  - {shift: [6, 3], speed_kmh: 20, pedal: 0}\n"
               "  - {shift: [4, 6], speed_kmh: 15, pedal: 0.5, grade_percent: 2}");
  const Powertrain pt = parsePowertrain(text, "every-type.yaml", ATSHIFT_GEARBOX_DIR);
  ASSERT_EQ(pt.scenarios.size(), 4u);
  EXPECT_FALSE(pt.scenarios[0].pedal.has_value());  // road load
  EXPECT_EQ(pt.scenarios[1].from_gear, "2");
  EXPECT_EQ(pt.scenarios[1].to_gear, "1");
  EXPECT_DOUBLE_EQ(pt.scenarios[1].pedal.value(), 1.0);
  EXPECT_DOUBLE_EQ(pt.scenarios[2].pedal.value(), 0.0);
  EXPECT_DOUBLE_EQ(pt.scenarios[3].pedal.value(), 0.5);
  EXPECT_DOUBLE_EQ(pt.scenarios[3].grade_percent, 2.0);
}

TEST_P(MalformedPowertrain, ThrowsInputErrorNamingFileLineItemAndReason) {
  testing::expectInputErrorFor(malformedPath(GetParam().file), GetParam(), [](const std::string& path) { loadPowertrain(path); });
}

TEST_P(MalformedPowertrain, FileSaysWhatItsDefectIsAndMarksTheLine) {
  testing::expectDefectMarkedAt(malformedPath(GetParam().file), GetParam());
}

INSTANTIATE_TEST_SUITE_P(Loader, MalformedPowertrain, ::testing::ValuesIn(kMalformed), testing::malformedCaseName);

TEST(MalformedPowertrains, EveryFileInTheDirectoryHasATableRow) {
  std::set<std::string> listed;
  for (const MalformedCase& c : kMalformed) EXPECT_TRUE(listed.insert(c.file).second) << "twice: " << c.file;
  std::set<std::string> present;
  for (const auto& entry : fs::directory_iterator(testing::dataPath("malformed_powertrain")))
    if (entry.path().extension() == ".yaml") present.insert(entry.path().filename().string());
  EXPECT_EQ(listed, present);
  EXPECT_GE(present.size(), 10u);
}

TEST(MalformedPowertrains, EachDefectKindIsDistinct) {
  std::set<std::string> kinds;
  for (const MalformedCase& c : kMalformed)
    EXPECT_TRUE(kinds.insert(std::string(c.item) + "|" + c.reason + "|" + c.detail).second) << c.file;
}

}  // namespace
}  // namespace atshift
