// Loader validation (docs/formats.md §1–§2, the gear checks of §2.6): every file in
// tests/data/malformed/ has exactly one defect, and loading it throws an InputError that names
// the file, the exact line of the defect, the offending item and the reason. Plus the positive
// side: every gearbox in gearboxes/ loads, and a gearbox written by gearboxToYaml loads back
// to identical ratios.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "atshift/core/input_error.hpp"
#include "atshift/gearbox/gear_kinematics.hpp"
#include "atshift/formats/gearbox_loader.hpp"
#include "atshift/formats/gearbox_writer.hpp"
#include "support/malformed_file.hpp"

namespace atshift {
namespace {

namespace fs = std::filesystem;

std::string malformedPath(const std::string& file) {
  return std::string(ATSHIFT_TEST_DATA_DIR) + "/malformed/" + file;
}

/// Every gearbox file (format atshift-gearbox/1) in gearboxes/, sorted; powertrain files and
/// anything else are left out.
std::vector<std::string> gearboxFiles() {
  std::vector<std::string> files;
  for (const auto& entry : fs::directory_iterator(ATSHIFT_GEARBOX_DIR)) {
    if (entry.path().extension() != ".yaml") continue;
    const YAML::Node root = YAML::LoadFile(entry.path().string());
    if (root.IsMap() && root["format"] && root["format"].as<std::string>() == "atshift-gearbox/1")
      files.push_back(entry.path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

using testing::MalformedCase;

// One row per file; each file's first line says what its defect is, and the defect line
// carries the comment "# <- defect".
const MalformedCase kMalformed[] = {
    {"unknown_top_level_key.yaml", 6, "gear_ratio", "unknown key 'gear_ratio'", ""},
    {"unknown_gearset_key.yaml", 19, "gearsets.P3.planet_radius", "unknown key 'planet_radius'", ""},
    {"duplicate_body.yaml", 11, "bodies.S1", "duplicate key (first given on line 8)", ""},
    {"duplicate_element.yaml", 31, "shift_elements.B2", "duplicate key (first given on line 27)", ""},
    {"duplicate_gear.yaml", 38, "gears.5", "duplicate key (first given on line 36)", ""},
    {"missing_required_key.yaml", 18, "gearsets.P2.carrier", "missing required key 'carrier'", ""},
    {"missing_capacity.yaml", 29, "shift_elements.B4.capacity", "missing required key 'capacity'", ""},
    {"wrong_format.yaml", 2, "format", "unsupported format 'atshift-gearbox/2': expected atshift-gearbox/1", ""},
    {"powertrain_format.yaml", 2, "format", "unsupported format 'atshift-powertrain/1'", ""},
    {"member_missing_body.yaml", 20, "gearsets.P4.sun", "unknown body 'S9'", ""},
    {"element_missing_body.yaml", 24, "shift_elements.K2.clutch[1]", "unknown body 'C1S3'", ""},
    {"brake_missing_body.yaml", 28, "shift_elements.B3.brake", "unknown body 'R1C2'", ""},
    {"input_missing_body.yaml", 4, "input", "unknown body 'shaft'", ""},
    {"gear_missing_element.yaml", 35, "gears.4[2]", "unknown shift element 'B6'", ""},
    {"body_twice_in_gearset.yaml", 21, "gearsets.P5.carrier", "body 'S5' is used twice in one gearset", ""},
    {"two_members_on_housing.yaml", 17, "gearsets.P1.carrier", "two members of one set on the housing", ""},
    {"nonpositive_inertia.yaml", 12, "bodies.C4R5", "expected a positive number, got -0.35", ""},
    {"zero_inertia.yaml", 8, "bodies.S1", "expected a positive number, got 0", ""},
    {"nan_inertia.yaml", 15, "bodies.S5", "expected a finite number, got '.nan'", ""},
    {"absurd_inertia.yaml", 7, "bodies.turbine", "inertia 1e30 kg·m² is absurd", ""},
    {"non_numeric_inertia.yaml", 11, "bodies.R2C3R4", "expected a number, got 'heavy'", ""},
    {"nonpositive_radius.yaml", 17, "gearsets.P1.sun_radius", "expected a positive number, got -0.072", ""},
    {"absurd_radius.yaml", 20, "gearsets.P4.ring_radius", "radius 160 m is absurd", ""},
    {"nonpositive_capacity.yaml", 28, "shift_elements.B3.capacity", "expected a positive number, got 0", ""},
    {"absurd_capacity.yaml", 23, "shift_elements.K1.capacity", "capacity 8e12 N·m is absurd", ""},
    {"double_pinion_sun_ge_ring.yaml", 17, "gearsets.P1", "sun must be smaller than ring in a double-pinion set", ""},
    {"double_pinion_sun_eq_ring_teeth.yaml", 18, "gearsets.P2", "sun must be smaller than ring in a double-pinion set", ""},
    {"unknown_gearset_type.yaml", 19, "gearsets.P3.type", "unknown gearset type 'ravigneaux'", ""},
    {"radii_and_teeth.yaml", 18, "gearsets.P2", "give either sun_radius and ring_radius or teeth, not both", ""},
    {"radius_missing.yaml", 21, "gearsets.P5", "expected sun_radius and ring_radius, or teeth", ""},
    {"noninteger_teeth.yaml", 19, "gearsets.P3.teeth.sun", "expected a whole number, got '23.5'", ""},
    {"too_few_teeth.yaml", 20, "gearsets.P4.teeth.sun", "expected a tooth count between 3 and 10000, got 2", ""},
    {"clutch_to_itself.yaml", 25, "shift_elements.K3.clutch", "a clutch must join two different bodies", ""},
    {"clutch_three_bodies.yaml", 24, "shift_elements.K2.clutch", "a clutch joins exactly two bodies", ""},
    {"clutch_and_brake.yaml", 26, "shift_elements.B1", "expected exactly one of 'clutch: [body, body]' or 'brake: body'", ""},
    {"brake_on_housing.yaml", 26, "shift_elements.B1.brake", "'housing' is not a body here", ""},
    {"clutch_to_housing.yaml", 23, "shift_elements.K1.clutch[1]", "'housing' is not a body here", ""},
    {"element_twice_in_gear.yaml", 37, "gears.6[2]", "shift element 'K3' is listed twice in this gear", ""},
    {"gear_not_a_list.yaml", 38, "gears.7", "expected a list", ""},
    {"yaml_syntax_error.yaml", 34, "", "YAML syntax error: illegal flow end", ""},
    {"yaml_bad_indentation.yaml", 8, "", "YAML syntax error: illegal map value", ""},
    {"under_constrained_gear.yaml", 34, "gears.3", "under-constrained", "leave 2 degrees of freedom (constraint rank 7 for 9 body speeds)"},
    {"over_constrained_gear.yaml", 39, "gears.8", "over-constrained", "leave 0 degrees of freedom (constraint rank 9 for 9 body speeds)"},
    {"redundant_locks_gear.yaml", 34, "gears.3", "over-constrained", "are not independent (constraint rank 8 for 9 body speeds, 9 constraints)"},
    {"input_held_still.yaml", 36, "gears.5", "hold the input body 'turbine' still", ""},
    {"output_not_turning.yaml", 33, "gears.2", "give output 'C5' zero speed for a turning input", ""},
    {"housing_body_name.yaml", 16, "bodies.housing", "'housing' is reserved for the casing", ""},
    {"housing_as_input.yaml", 4, "input", "'housing' is not a body here", ""},
    {"input_equals_output.yaml", 5, "output", "output must be a different body from input", ""},
    {"no_gears.yaml", 31, "gears", "expected at least one gear", ""},
    {"actuator_capacity_disagrees.yaml", 27, "shift_elements.K3.capacity", "capacity 8000 N·m disagrees with its actuator's C(p_max, 0)", "= 9249.408 N·m: expected agreement within 1 %"},
    {"actuator_max_below_return.yaml", 33, "shift_elements.K3.actuator.max_pressure", "the maximum pressure 120000 Pa must exceed the return-spring pressure 150000 Pa", ""},
    {"actuator_friction_not_from_zero.yaml", 36, "shift_elements.K3.actuator.friction.slip_rad_s", "the table must start at slip 0", ""},
    {"actuator_mu_above_one.yaml", 36, "shift_elements.K3.actuator.friction.mu[2]", "friction coefficient mu 1.46 is absurd", ""},
    {"actuator_unknown_key.yaml", 37, "shift_elements.K3.actuator.spring_rate", "unknown key 'spring_rate'", ""},
    {"actuator_fractional_surfaces.yaml", 30, "shift_elements.K3.actuator.friction_surfaces", "expected a whole number, got '12.5'", ""},
    {"actuator_zero_time_constant.yaml", 34, "shift_elements.K3.actuator.time_constant", "expected a positive pressure time constant in s, got 0", ""},
    {"actuator_missing_fill_time.yaml", 29, "shift_elements.K3.actuator.fill_time", "missing required key 'fill_time'", ""},
};

class MalformedGearbox : public ::testing::TestWithParam<MalformedCase> {};

TEST_P(MalformedGearbox, ThrowsInputErrorNamingFileLineItemAndReason) {
  testing::expectInputErrorFor(malformedPath(GetParam().file), GetParam(), [](const std::string& path) { loadGearbox(path); });
}

TEST_P(MalformedGearbox, FileSaysWhatItsDefectIsAndMarksTheLine) {
  testing::expectDefectMarkedAt(malformedPath(GetParam().file), GetParam());
}

INSTANTIATE_TEST_SUITE_P(Loader, MalformedGearbox, ::testing::ValuesIn(kMalformed), testing::malformedCaseName);

TEST(MalformedGearboxes, EveryFileInTheDirectoryHasATableRow) {
  std::set<std::string> listed;
  for (const MalformedCase& c : kMalformed) EXPECT_TRUE(listed.insert(c.file).second) << "twice: " << c.file;
  std::set<std::string> present;
  for (const auto& entry : fs::directory_iterator(std::string(ATSHIFT_TEST_DATA_DIR) + "/malformed"))
    if (entry.path().extension() == ".yaml") present.insert(entry.path().filename().string());
  EXPECT_EQ(listed, present);
  EXPECT_GE(present.size(), 20u);
}

TEST(MalformedGearboxes, EachDefectKindIsDistinct) {
  // Different files are different kinds of error: no two rows expect the same item and reason.
  std::set<std::string> kinds;
  for (const MalformedCase& c : kMalformed)
    EXPECT_TRUE(kinds.insert(std::string(c.item) + "|" + c.reason + "|" + c.detail).second) << c.file;
}

TEST(GearboxLoader, ParseGearboxErrorsNameTheLabel) {
  try {
    parseGearbox("format: atshift-gearbox/1\nname: x\ninput: a\n", "in-memory text");
    FAIL() << "an incomplete gearbox parsed";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "in-memory text");
    EXPECT_NE(std::string(e.what()).find("missing required key 'bodies'"), std::string::npos) << e.what();
  }
  try {
    parseGearbox("format: [atshift-gearbox/1\n", "broken text");
    FAIL() << "a YAML syntax error parsed";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "broken text");
    EXPECT_NE(std::string(e.what()).find("YAML syntax error"), std::string::npos) << e.what();
  }
}

TEST(GearboxLoader, MissingFileIsAnInputError) {
  const std::string path = malformedPath("no-such-file.yaml");
  try {
    loadGearbox(path);
    FAIL() << "a missing file loaded";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_NE(std::string(e.what()).find("cannot open file"), std::string::npos) << e.what();
  }
}

TEST(GearboxLoader, EveryGearboxInGearboxesLoads) {
  const std::vector<std::string> files = gearboxFiles();
  ASSERT_GE(files.size(), 3u) << "expected the reference and the real gearboxes";
  bool reference_seen = false;
  for (const std::string& file : files) {
    SCOPED_TRACE(file);
    Gearbox gearbox;
    ASSERT_NO_THROW(gearbox = loadGearbox(file));
    EXPECT_EQ(gearbox.source_file, file);
    EXPECT_GE(gearbox.numGears(), 1);
    for (const Gear& gear : gearbox.gears) EXPECT_GT(gear.line, 0) << gear.name;
    if (fs::path(file).filename() == "nezhadali2015-9speed.yaml") reference_seen = true;
  }
  EXPECT_TRUE(reference_seen);
}

TEST(GearboxLoader, PowertrainFileIsNotAGearbox) {
  const std::string path = std::string(ATSHIFT_GEARBOX_DIR) + "/a40g-hauler.yaml";
  if (!fs::exists(path)) GTEST_SKIP() << "no powertrain file";
  try {
    loadGearbox(path);
    FAIL() << "a powertrain file loaded as a gearbox";
  } catch (const InputError& e) {
    EXPECT_EQ(e.item(), "format");
    EXPECT_NE(std::string(e.what()).find("unsupported format 'atshift-powertrain/1'"), std::string::npos) << e.what();
  }
}

TEST(GearboxLoader, ReferenceGearboxAsDeclared) {
  const Gearbox gearbox = loadGearbox(std::string(ATSHIFT_GEARBOX_DIR) + "/nezhadali2015-9speed.yaml");
  EXPECT_EQ(gearbox.numBodies(), 9);
  EXPECT_EQ(gearbox.numGearsets(), 5);
  EXPECT_EQ(gearbox.numElements(), 8);
  ASSERT_EQ(gearbox.numGears(), 9);
  EXPECT_EQ(gearbox.bodies[gearbox.input].name, "turbine");
  EXPECT_EQ(gearbox.bodies[gearbox.output].name, "C5");
  const double alphas[5] = {0.45, 0.5, 0.55, 0.6, 0.45};
  for (int j = 0; j < 5; ++j) EXPECT_NEAR(gearbox.gearsets[j].alpha(), alphas[j], 1e-15);
  EXPECT_NEAR(gearKinematics(gearbox, gearbox.gears[0].engaged).ratio, 58.0 / 15.0, 1e-12);
  for (int g = 0; g < 9; ++g) EXPECT_EQ(gearbox.gears[g].name, std::to_string(g + 1));
}

TEST(GearboxLoader, AnActuatedElementWithoutCapacityTakesItsStaticCapacityAtMaxPressure) {
  // The file whose K3 states a capacity of 8000 N·m against its actuator's 9249 N·m, without the
  // capacity line: the actuator is then the one source of the number.
  std::ifstream in(malformedPath("actuator_capacity_disagrees.yaml"));
  std::string text, line;
  while (std::getline(in, line))
    if (line.find("<- defect") == std::string::npos) text += line + "\n";
  const Gearbox gearbox = parseGearbox(text, "K3 without capacity");
  const ShiftElement& k3 = gearbox.elements[static_cast<std::size_t>(gearbox.findElement("K3"))];
  ASSERT_TRUE(k3.actuator.has_value());
  const double by_hand = 0.14 * 12 * 0.16 * 0.0186 * (2.0e6 - 1.5e5);
  EXPECT_NEAR(k3.capacity, by_hand, 1e-9 * by_hand);
  EXPECT_EQ(k3.actuator->friction_surfaces, 12);
  EXPECT_EQ(k3.actuator->fill_time, 0.08);
  EXPECT_EQ(k3.actuator->friction_mu.size(), 6u);
  // The other elements have none, and keep their declared capacities.
  EXPECT_FALSE(gearbox.elements[0].actuator.has_value());
  EXPECT_EQ(gearbox.elements[0].capacity, 8000.0);
  // Within 1 % the two sources agree: 9200 N·m is accepted beside 9249 N·m, 9100 N·m is not.
  const auto with_capacity = [&](const std::string& value) {
    std::string copy = text;
    copy.replace(copy.find("    actuator:"), 0, "    capacity: " + value + "\n");
    return parseGearbox(copy, "K3 with capacity " + value);
  };
  EXPECT_EQ(with_capacity("9200").elements[2].capacity, 9200.0);
  EXPECT_THROW(with_capacity("9100"), InputError);
}

class GearboxRoundTrip : public ::testing::TestWithParam<std::string> {};

TEST_P(GearboxRoundTrip, WriterOutputParsesToIdenticalRatios) {
  const Gearbox original = loadGearbox(GetParam());
  const std::string text = gearboxToYaml(original, "round trip of " + GetParam() + "\nsecond header line");
  Gearbox copy;
  ASSERT_NO_THROW(copy = parseGearbox(text, "round-trip")) << text;
  EXPECT_EQ(copy.name, original.name);
  EXPECT_EQ(copy.input, original.input);
  EXPECT_EQ(copy.output, original.output);
  ASSERT_EQ(copy.numBodies(), original.numBodies());
  for (int i = 0; i < original.numBodies(); ++i) {
    EXPECT_EQ(copy.bodies[i].name, original.bodies[i].name);
    EXPECT_EQ(copy.bodies[i].inertia, original.bodies[i].inertia);
  }
  ASSERT_EQ(copy.numGearsets(), original.numGearsets());
  for (int j = 0; j < original.numGearsets(); ++j) {
    const Gearset &a = original.gearsets[j], &b = copy.gearsets[j];
    EXPECT_EQ(b.name, a.name);
    EXPECT_EQ(b.type, a.type);
    EXPECT_EQ(b.sun, a.sun);
    EXPECT_EQ(b.ring, a.ring);
    EXPECT_EQ(b.carrier, a.carrier);
    EXPECT_EQ(b.given_as_teeth, a.given_as_teeth);
    EXPECT_EQ(b.alpha(), a.alpha()) << a.name;
  }
  ASSERT_EQ(copy.numElements(), original.numElements());
  for (int e = 0; e < original.numElements(); ++e) {
    EXPECT_EQ(copy.elements[e].name, original.elements[e].name);
    EXPECT_EQ(copy.elements[e].kind, original.elements[e].kind);
    EXPECT_EQ(copy.elements[e].first, original.elements[e].first);
    EXPECT_EQ(copy.elements[e].second, original.elements[e].second);
    EXPECT_EQ(copy.elements[e].capacity, original.elements[e].capacity);
    ASSERT_EQ(copy.elements[e].actuator.has_value(), original.elements[e].actuator.has_value());
    if (const auto& a = original.elements[e].actuator) {
      const ElementActuator& b = *copy.elements[e].actuator;
      EXPECT_EQ(b.piston_area, a->piston_area);
      EXPECT_EQ(b.friction_surfaces, a->friction_surfaces);
      EXPECT_EQ(b.mean_radius, a->mean_radius);
      EXPECT_EQ(b.return_spring_pressure, a->return_spring_pressure);
      EXPECT_EQ(b.max_pressure, a->max_pressure);
      EXPECT_EQ(b.time_constant, a->time_constant);
      EXPECT_EQ(b.fill_time, a->fill_time);
      EXPECT_EQ(b.friction_slip, a->friction_slip);
      EXPECT_EQ(b.friction_mu, a->friction_mu);
    }
  }
  ASSERT_EQ(copy.numGears(), original.numGears());
  for (int g = 0; g < original.numGears(); ++g) {
    EXPECT_EQ(copy.gears[g].name, original.gears[g].name);
    EXPECT_EQ(copy.gears[g].engaged, original.gears[g].engaged);
    EXPECT_EQ(gearKinematics(copy, copy.gears[g].engaged).ratio,
              gearKinematics(original, original.gears[g].engaged).ratio)
        << "gear " << original.gears[g].name;
  }
  // Writing the copy gives the same text: the writer is a fixed point after one round.
  EXPECT_EQ(gearboxToYaml(copy, "round trip of " + GetParam() + "\nsecond header line"), text);
}

std::string fileStem(const ::testing::TestParamInfo<std::string>& info) {
  std::string name = fs::path(info.param).stem().string();
  for (char& ch : name)
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  return name;
}

INSTANTIATE_TEST_SUITE_P(Gearboxes, GearboxRoundTrip, ::testing::ValuesIn(gearboxFiles()), fileStem);

}  // namespace
}  // namespace atshift
