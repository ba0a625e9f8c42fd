// Control histories from CSV (control_history.hpp): a valid file reads back its samples; each
// bad value (not a number, infinite, negative time or fuel, fuel above fuel_max, a torque
// beyond the element's capacity, times not increasing) is an InputError naming the file, the
// line and the column.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "atshift/core/input_error.hpp"
#include "atshift/formats/gearbox_loader.hpp"
#include "atshift/formats/control_history_csv.hpp"
#include "support/cli_runner.hpp"
#include "support/test_paths.hpp"

namespace atshift {
namespace {

class ControlHistoryCsv : public ::testing::Test {
 protected:
  void SetUp() override { gearbox = loadGearbox(testing::referenceGearbox()); }
  std::string write(const std::string& text) {
    std::remove(path.c_str());
    path = testing::tempPath("controls.csv");  // per process: ctest runs tests in parallel
    std::ofstream(path) << text;
    return path;
  }
  void TearDown() override { std::remove(path.c_str()); }
  Gearbox gearbox;
  std::string path;
};

TEST_F(ControlHistoryCsv, ReadsAValidFile) {
  const ControlHistory h = readControlHistoryCsv(write("# comment\nt,u_f,B5,K3\n0,40,-900,0\n0.05,0,0,-4000\n"), gearbox, 300.0);
  ASSERT_EQ(h.times.size(), 2u);
  EXPECT_EQ(h.elements, (std::vector<int>{gearbox.findElement("B5"), gearbox.findElement("K3")}));
  EXPECT_DOUBLE_EQ(h.values(1, 2), -4000.0);
}

TEST_F(ControlHistoryCsv, BadValuesNameTheLineAndColumn) {
  struct Case {
    const char* row;  // the second data row, line 3
    const char* item;
  };
  const Case cases[] = {
      {"0.1,nan,0,0", "column 2"},   {"0.1,inf,0,0", "column 2"},    {"0.1,40,-inf,0", "column 3"},
      {"0.1,40,0,1e999", "column 4"}, {"0.1,40,0,abc", "column 4"},   {"0,40,0,0", "t"},
      {"0.1,-1,0,0", "u_f"},          {"0.1,300.5,0,0", "u_f"},       {"0.1,1e30,0,0", "u_f"},
      {"0.1,40,12000.5,0", "B5"},     {"0.1,40,0,-8000.5", "K3"},     {"0.1,40,0,1e30", "K3"},
      {"0.1,40,0", "row"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.row);
    const std::string file = write(std::string("t,u_f,B5,K3\n0,40,0,0\n") + c.row + "\n");
    try {
      readControlHistoryCsv(file, gearbox, 300.0);
      ADD_FAILURE() << "accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), file);
      EXPECT_EQ(e.line(), 3) << e.what();
      EXPECT_EQ(e.item(), c.item) << e.what();
    }
  }
  try {
    readControlHistoryCsv(write("t,u_f\n-0.5,40\n"), gearbox, 300.0);
    ADD_FAILURE() << "negative time accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.item(), "t");
  }
}

TEST_F(ControlHistoryCsv, PressureCommandsAreReadInBarWithinTheirActuatorsRange) {
  // <element>_pressure columns (docs/formats.md §4), for a gearbox whose elements have actuators:
  // the history says so, and each command must be within [0, p_max]; a pressure column for an
  // element without an actuator, or torques and pressures mixed, are errors naming the header.
  const Gearbox actuated = loadGearbox(testing::gearboxPath("nezhadali2015-9speed-actuated.yaml"));
  const double p_max = actuated.elements[actuated.findElement("K3")].actuator->max_pressure / 1e5;
  const ControlHistory h = readControlHistoryCsv(write("t,u_f,B5_pressure,K3_pressure\n0,40,18,0\n0.2,40,0,5.5\n"), actuated, 300.0);
  EXPECT_TRUE(h.pressure_commands);
  EXPECT_EQ(h.elements, (std::vector<int>{actuated.findElement("B5"), actuated.findElement("K3")}));
  EXPECT_DOUBLE_EQ(h.values(1, 2), 5.5);
  EXPECT_FALSE(readControlHistoryCsv(write("t,u_f,B5,K3\n0,40,0,0\n"), actuated, 300.0).pressure_commands);
  struct Case {
    std::string text;
    int line;
    const char* item;
  };
  const Case cases[] = {
      {"t,u_f,B5_pressure,K3_pressure\n0,40,18,0\n0.1,40,0," + std::to_string(p_max * 1.001) + "\n", 3, "K3_pressure"},
      {"t,u_f,B5_pressure,K3_pressure\n0,40,18,0\n0.1,40,-0.1,0\n", 3, "B5_pressure"},
      {"t,u_f,B5_pressure,K3\n0,40,18,0\n", 1, "header"},
      {"t,u_f,B5,K3_pressure\n0,40,0,0\n", 1, "header"},
      {"t,u_f,X9_pressure\n0,40,0\n", 1, "header"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.text);
    try {
      readControlHistoryCsv(write(c.text), actuated, 300.0);
      ADD_FAILURE() << "accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.line(), c.line) << e.what();
      EXPECT_EQ(e.item(), c.item) << e.what();
    }
  }
  try {  // the plain gearbox: no actuators
    readControlHistoryCsv(write("t,u_f,K3_pressure\n0,40,0\n"), gearbox, 300.0);
    ADD_FAILURE() << "a pressure command without an actuator accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no actuator"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace atshift
