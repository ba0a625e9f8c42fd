// Each additional real gearbox reproduces its published ratios to the published precision
// (tests/data/published_ratios.yaml, with the sources cited there and in the files).
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>

#include "atshift/gearbox/gear_kinematics.hpp"
#include "atshift/formats/gearbox_loader.hpp"
#include "support/test_paths.hpp"

namespace atshift {
namespace {

TEST(PublishedRatios, EveryRealGearboxReproducesItsPublishedTable) {
  const YAML::Node entries = YAML::LoadFile(testing::dataPath("published_ratios.yaml"));
  ASSERT_GE(entries.size(), 2u);
  for (const YAML::Node& entry : entries) {
    const std::string file = entry["file"].as<std::string>();
    SCOPED_TRACE(file);
    const Gearbox gearbox = loadGearbox(testing::gearboxPath(file));
    const int decimals = entry["decimals"].as<int>();
    const double unit = std::pow(10.0, decimals);
    const YAML::Node ratios = entry["ratios"];
    EXPECT_EQ(static_cast<int>(ratios.size()), gearbox.numGears());
    for (auto it = ratios.begin(); it != ratios.end(); ++it) {
      const YAML::Node key = it->first, value = it->second;  // copies: the iterator's pair is a temporary
      const std::string name = key.as<std::string>();
      const int g = gearbox.findGear(name);
      ASSERT_GE(g, 0) << "gear " << name;
      const double computed = gearKinematics(gearbox, gearbox.gears[g].engaged).ratio;
      EXPECT_EQ(std::round(computed * unit), std::round(value.as<double>() * unit))
          << "gear " << name << ": computed " << computed;
    }
  }
}

}  // namespace
}  // namespace atshift
