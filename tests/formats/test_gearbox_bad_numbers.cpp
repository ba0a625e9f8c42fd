// Bad numbers in gearbox files, table-driven from the files in gearboxes/: every numeric field
// (inertias, radii, tooth counts, capacities) of every gearbox, written in turn as NaN,
// infinity, an overflowing literal, 1e30 and -1e30, is an InputError at that field's line,
// naming that field, and saying what was expected.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <string>

#include "atshift/core/input_error.hpp"
#include "atshift/formats/gearbox_loader.hpp"
#include "support/numeric_fields.hpp"
#include "support/test_paths.hpp"

namespace atshift {
namespace {

std::vector<testing::NumericField> gearboxNumbers(const std::string& text) {
  // Gear tables hold element names; none of the other items that read as numbers are names.
  return testing::numericFields(text, [](const std::string& item) { return item == "gears" || item.rfind("gears.", 0) == 0; });
}

class GearboxBadNumbers : public ::testing::TestWithParam<std::string> {};

TEST_P(GearboxBadNumbers, EveryNumericFieldRejectsNanInfinityAndAbsurdValues) {
  const std::string text = testing::readText(GetParam());
  ASSERT_NO_THROW(parseGearbox(text, "reference.yaml"));
  const std::vector<testing::NumericField> fields = gearboxNumbers(text);
  ASSERT_GE(fields.size(), 10u) << "inertias, sizes and capacities";
  int cases = 0;
  for (const testing::NumericField& field : fields) {
    for (const std::string& bad : testing::universallyBadNumbers()) {
      ++cases;
      testing::expectBadNumberRejected(text, field, bad, [&](const std::string& bad_text) { parseGearbox(bad_text, "bad.yaml"); });
    }
  }
  EXPECT_GE(cases, 150);
}

TEST_P(GearboxBadNumbers, TinyInertiasAndRadiiAreAbsurd) {
  // Positive but below the sanity floors (1e-8 kg·m², 1e-4 m): denormals overflow 1/J.
  const std::string text = testing::readText(GetParam());
  int cases = 0;
  for (const testing::NumericField& field : gearboxNumbers(text)) {
    const bool inertia = field.item.rfind("bodies.", 0) == 0;
    const bool radius = field.item.rfind("gearsets.", 0) == 0 && field.item.size() > 7 &&
                        field.item.compare(field.item.size() - 7, 7, "_radius") == 0;
    if (!inertia && !radius) continue;
    for (const std::string& tiny : inertia ? std::vector<std::string>{"4.9e-324", "1e-320", "1e-300", "9e-9"}
                                           : std::vector<std::string>{"4.9e-324", "1e-320", "1e-300", "9e-5"}) {
      SCOPED_TRACE(field.item + " = " + tiny);
      ++cases;
      try {
        parseGearbox(testing::withValue(text, field, tiny), "tiny.yaml");
        ADD_FAILURE() << "accepted";
      } catch (const InputError& e) {
        EXPECT_EQ(e.line(), field.line) << e.what();
        EXPECT_EQ(e.item(), field.item) << e.what();
        EXPECT_NE(std::string(e.what()).find("is absurd: expected at least"), std::string::npos) << e.what();
      }
    }
  }
  EXPECT_GE(cases, 16);
}

TEST_P(GearboxBadNumbers, TinyActuatorSizesAreRejectedNamingTheKey) {
  // An actuator's mean radius below 1 mm or piston area below 10 mm² is a unit slip (mm for m):
  // rejected at its own key, not later as a capacity that disagrees.
  const std::string text = testing::readText(GetParam());
  for (const testing::NumericField& field : gearboxNumbers(text)) {
    const bool size = field.item.size() > 12 && (field.item.compare(field.item.size() - 12, 12, ".mean_radius") == 0 ||
                                                 field.item.compare(field.item.size() - 12, 12, ".piston_area") == 0);
    if (!size) continue;
    for (const char* tiny : {"4.9e-324", "1e-300", "9e-6"}) {
      SCOPED_TRACE(field.item + " = " + tiny);
      try {
        parseGearbox(testing::withValue(text, field, tiny), "tiny.yaml");
        ADD_FAILURE() << "accepted";
      } catch (const InputError& e) {
        EXPECT_EQ(e.line(), field.line) << e.what();
        EXPECT_EQ(e.item(), field.item) << e.what();
      }
    }
  }
}

TEST(GearboxBadNumbers, FieldsCoverEveryKindOfNumber) {
  const std::string text = testing::readText(testing::referenceGearbox());
  std::vector<std::string> items;
  for (const testing::NumericField& f : gearboxNumbers(text)) items.push_back(f.item);
  for (const char* expected : {"bodies.turbine", "gearsets.P1.sun_radius", "gearsets.P1.ring_radius", "shift_elements.K1.capacity"})
    EXPECT_NE(std::find(items.begin(), items.end(), expected), items.end()) << expected;
  bool teeth = false;
  for (const std::string& file : testing::allGearboxFiles())
    for (const testing::NumericField& f : gearboxNumbers(testing::readText(file))) teeth |= f.item.find(".teeth.") != std::string::npos;
  EXPECT_TRUE(teeth) << "some gearbox in gearboxes/ gives a set by tooth counts";
}

std::string stem(const ::testing::TestParamInfo<std::string>& info) {
  std::string name = info.param.substr(info.param.find_last_of('/') + 1);
  name = name.substr(0, name.find('.'));
  for (char& c : name)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return name;
}

INSTANTIATE_TEST_SUITE_P(Gearboxes, GearboxBadNumbers, ::testing::ValuesIn(testing::allGearboxFiles()), stem);

}  // namespace
}  // namespace atshift
