// Names in gearbox files (bodies, gearsets, shift elements, gears) are identifiers: a control
// character or more than 128 characters is an InputError at the entry's line, naming the
// section; names with YAML's special characters are fine and survive the writer's round trip
// (fit --out writes such files).
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <string>

#include "atshift/core/input_error.hpp"
#include "atshift/gearbox/gear_table.hpp"
#include "atshift/gearbox/gearbox_assembly.hpp"
#include "atshift/formats/gearbox_loader.hpp"
#include "atshift/formats/gearbox_writer.hpp"
#include "support/test_paths.hpp"

namespace atshift {
namespace {

std::string reference() { return testing::readText(testing::referenceGearbox()); }

/// The reference text with the name `from` replaced by `to` wherever it appears as a word.
std::string renamed(std::string text, const std::string& from, const std::string& to) {
  for (std::size_t at = 0; (at = text.find(from, at)) != std::string::npos;) {
    const char before = at == 0 ? ' ' : text[at - 1];
    const char after = at + from.size() < text.size() ? text[at + from.size()] : ' ';
    const bool word = !std::isalnum(static_cast<unsigned char>(before)) && !std::isalnum(static_cast<unsigned char>(after));
    if (word) {
      text.replace(at, from.size(), to);
      at += to.size();
    } else {
      at += from.size();
    }
  }
  return text;
}

struct NameCase {
  const char* name;     // an existing name of the reference gearbox
  const char* section;  // its map
  int line;             // its entry's line in the reference file
};

/// The line of `name`'s entry in `section` of the reference file (counted, so that comments added
/// to the file do not move the expectation).
int entryLine(const std::string& section, const std::string& name) {
  const std::string text = reference();
  int line = 1;
  bool inside = false;
  for (std::size_t at = 0; at < text.size();) {
    const std::size_t end = std::min(text.find('\n', at), text.size());
    const std::string row = text.substr(at, end - at);
    if (row.rfind(section + ":", 0) == 0) inside = true;
    const std::size_t first = row.find_first_not_of(' ');
    if (inside && first != std::string::npos && first > 0 && row.compare(first, name.size() + 1, name + ":") == 0) return line;
    at = end + 1;
    ++line;
  }
  return -1;
}

const NameCase kNames[] = {{"S1", "bodies", entryLine("bodies", "S1")},
                           {"P1", "gearsets", entryLine("gearsets", "P1")},
                           {"K1", "shift_elements", entryLine("shift_elements", "K1")},
                           {"\"1\"", "gears", entryLine("gears", "\"1\"")}};

TEST(GearboxNames, ControlCharactersAndOverlongNamesAreRejected) {
  const std::string text = reference();
  for (const NameCase& c : kNames) {
    for (const std::string& bad : {std::string("\"a\\u0000b\""), std::string("\"tab\\there\""), std::string("\"x\\u007f\""),
                                   std::string(129, 'n'), std::string("\"\"")}) {
      SCOPED_TRACE(std::string(c.section) + " renamed to " + bad.substr(0, 20));
      const std::string changed = renamed(text, c.name, bad);
      try {
        parseGearbox(changed, "names.yaml");
        ADD_FAILURE() << "accepted";
      } catch (const InputError& e) {
        EXPECT_EQ(e.item(), c.section) << e.what();
        EXPECT_EQ(e.line(), c.line) << e.what();
      }
    }
  }
}

TEST(GearboxNames, NamesWithYamlSpecialCharactersRoundTrip) {
  std::string text = reference();
  text = renamed(text, "S1", "\"sun 1: #a [b] {c}, 'd'\"");
  text = renamed(text, "\"9\"", "\"top gear \\\"9\\\"\"");
  text = renamed(text, "K2", "\"ü-clutch\"");
  const Gearbox box = parseGearbox(text, "special.yaml");
  EXPECT_GE(box.findBody("sun 1: #a [b] {c}, 'd'"), 0);
  EXPECT_GE(box.findGear("top gear \"9\""), 0);
  const Gearbox again = parseGearbox(gearboxToYaml(box, "round trip"), "again.yaml");
  EXPECT_GE(again.findBody("sun 1: #a [b] {c}, 'd'"), 0);
  EXPECT_GE(again.findGear("top gear \"9\""), 0);
  EXPECT_GE(again.findElement("ü-clutch"), 0);
  EXPECT_EQ(buildGearTable(again, assembleGearbox(again)).gears.size(), 9u);
}

TEST(GearboxNames, A128CharacterNameIsAcceptedAndRoundTrips) {
  const std::string name(128, 'g');
  const Gearbox box = parseGearbox(renamed(reference(), "\"9\"", name), "long.yaml");
  EXPECT_GE(parseGearbox(gearboxToYaml(box, ""), "again.yaml").findGear(name), 0);
}

}  // namespace
}  // namespace atshift
