// Gearbox texts that broke the fuzz oracle (tests/fuzz/fuzz_gearbox_loader.cpp), kept in
// tests/data/fuzz_regressions/gearbox/: each is parsed with parseGearbox as the fuzzer does;
// if it loads it must be usable (gear table, reduced gearboxes, writer round trip), else only an
// InputError may come out, never another exception.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "atshift/core/input_error.hpp"
#include "atshift/gearbox/gear_table.hpp"
#include "atshift/gearbox/gearbox_assembly.hpp"
#include "atshift/formats/gearbox_loader.hpp"
#include "atshift/formats/gearbox_writer.hpp"
#include "atshift/gearbox/reduced_gearbox.hpp"
#include "support/test_paths.hpp"

namespace atshift {
namespace {

namespace fs = std::filesystem;

TEST(GearboxFuzzRegressions, OnlyInputErrorsComeOut) {
  int files = 0;
  for (const std::string& path : testing::regressionInputs(testing::dataPath("fuzz_regressions/gearbox"))) {
    ++files;
    const std::string name = fs::path(path).filename().string();
    SCOPED_TRACE(name);
    try {
      const Gearbox box = parseGearbox(testing::readText(path), name);
      const GearboxAssembly assembly = assembleGearbox(box);
      const GearTable table = buildGearTable(box, assembly);
      for (const Shift& shift : table.upshifts) ReducedGearbox reduced(box, assembly, shift.locked);
      EXPECT_NO_THROW(parseGearbox(gearboxToYaml(box, "round trip"), "round-trip.yaml"));
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
    } catch (const std::exception& e) {
      ADD_FAILURE() << "not an InputError: " << e.what();
    }
  }
  if (files == 0) GTEST_SKIP() << "no gearbox regressions yet";
}

}  // namespace
}  // namespace atshift
