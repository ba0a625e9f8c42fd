// Powertrain inputs that broke the fuzz oracle (tests/fuzz/fuzz_powertrain_loader.cpp), kept in
// tests/data/fuzz_regressions/powertrain/: each is parsed as the fuzzer parses it
// (parsePowertrain with gearboxes/ as the base directory) and, if it loads, the steady operating
// point of every scenario is computed. Only InputErrors may come out, never another exception.
#include <gtest/gtest.h>

#include <filesystem>
#include <optional>
#include <string>

#include "atshift/core/input_error.hpp"
#include "atshift/powertrain/operating_point.hpp"
#include "atshift/formats/powertrain_loader.hpp"
#include "support/test_paths.hpp"

namespace atshift {
namespace {

namespace fs = std::filesystem;

TEST(PowertrainFuzzRegressions, OnlyInputErrorsComeOut) {
  int files = 0, input_errors = 0;
  for (const std::string& path : testing::regressionInputs(testing::dataPath("fuzz_regressions/powertrain"))) {
    ++files;
    const std::string name = fs::path(path).filename().string();
    SCOPED_TRACE(name);
    try {
      const Powertrain pt = parsePowertrain(testing::readText(path), name, ATSHIFT_GEARBOX_DIR);
      for (const ShiftScenario& s : pt.scenarios) steadyOperatingPoint(pt, s.from_index, s.speed_kmh);
    } catch (const InputError& e) {
      ++input_errors;
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
    } catch (const NoSteadyOperatingPoint& e) {  // the library's domain error (the CLI names the file)
      ++input_errors;
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
    } catch (const std::exception& e) {
      ADD_FAILURE() << "not an InputError or a NoSteadyOperatingPoint: " << e.what();
    }
  }
  EXPECT_GE(files, 1);
  EXPECT_EQ(input_errors, files) << "each regression input is bad input";
}

}  // namespace
}  // namespace atshift
