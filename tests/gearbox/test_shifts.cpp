// Every shift between two forward gears (docs/model.md §14): on every gearbox file each ordered
// pair of forward gears is listed once, as a direct shift or with the reason it is not one; a
// shift's elements partition the two gears' engaged sets; its direction and skip follow from
// the ratios; its inertia phase has 1 + (off-going) degrees of freedom, checked against the
// kernel of the reduced gearbox's K_r'; and both gears' speeds satisfy its held locks.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <set>

#include "atshift/formats/gearbox_loader.hpp"
#include "atshift/gearbox/gear_table.hpp"
#include "atshift/gearbox/gearbox_model.hpp"
#include "atshift/gearbox/reduced_gearbox.hpp"
#include "support/test_paths.hpp"

namespace atshift {
namespace {

std::vector<int> sorted(std::vector<int> v) {
  std::sort(v.begin(), v.end());
  return v;
}

std::vector<int> unite(const std::vector<int>& a, const std::vector<int>& b) {
  std::vector<int> out = a;
  out.insert(out.end(), b.begin(), b.end());
  return sorted(out);
}

class ShiftTableTest : public ::testing::TestWithParam<std::string> {};

TEST_P(ShiftTableTest, EveryOrderedPairOfForwardGearsIsADirectShiftWithConsistentElements) {
  const GearboxModel model(loadGearbox(GetParam()));
  const Gearbox& box = model.gearbox();
  const GearTable& table = model.gearTable();
  std::vector<int> forward;
  for (const GearEntry& entry : table.gears)
    if (entry.forward()) forward.push_back(entry.gear);
  std::set<std::pair<int, int>> seen;
  for (const IndirectPair& pair : table.indirect) EXPECT_TRUE(seen.insert({pair.from, pair.to}).second);
  for (const Shift& shift : table.shifts) {
    const std::string label = box.gears[shift.from].name + "-" + box.gears[shift.to].name;
    SCOPED_TRACE(label);
    EXPECT_TRUE(seen.insert({shift.from, shift.to}).second) << "listed twice";
    // Elements: held + off-going = the lower gear's, held + on-coming = the higher gear's.
    EXPECT_EQ(unite(shift.locked, shift.off_going), sorted(box.gears[shift.from].engaged));
    EXPECT_EQ(unite(shift.locked, shift.on_coming), sorted(box.gears[shift.to].engaged));
    EXPECT_EQ(shift.off_going.size(), shift.on_coming.size());
    // Direction and skip from the ratios.
    const double r_from = table.gears[shift.from].kinematics.ratio, r_to = table.gears[shift.to].kinematics.ratio;
    EXPECT_EQ(shift.upshift(), r_to < r_from);
    bool between = false;
    for (int g : forward) {
      const double r = table.gears[g].kinematics.ratio;
      between = between || (r < std::max(r_from, r_to) && r > std::min(r_from, r_to));
    }
    EXPECT_EQ(shift.skip, between);
    // Degrees of freedom: 1 + off-going, and the kernel of K_r' of the reduced gearbox.
    EXPECT_EQ(shift.degrees_of_freedom, 1 + static_cast<int>(shift.off_going.size()));
    const ReducedGearbox& reduced = model.reducedGearbox(shift.locked);
    const int r = reduced.numReduced();
    const Eigen::MatrixXd Kr = Eigen::MatrixXd(reduced.kktMatrix()).block(0, r, r, reduced.numGearsets());
    EXPECT_EQ(static_cast<int>(Eigen::MatrixXd(Kr.transpose()).fullPivLu().kernel().cols()), shift.degrees_of_freedom);
    // Both gears move within the inertia phase: their body speeds keep every held element locked.
    for (int gear : {shift.from, shift.to}) {
      const Eigen::VectorXd& w = table.gears[gear].kinematics.body_speeds;
      for (int e : shift.locked) {
        const ShiftElement& element = box.elements[e];
        const double second = element.second == kHousing ? 0.0 : w[element.second];
        EXPECT_NEAR(w[element.first], second, 1e-12 * w.cwiseAbs().maxCoeff()) << box.elements[e].name;
      }
    }
  }
  EXPECT_EQ(seen.size(), forward.size() * (forward.size() - 1));
  EXPECT_TRUE(table.indirect.empty()) << "on a real gearbox every pair is a direct shift: " << table.indirect.front().reason;
  // The upshifts between neighbours: the first forward gear up to the last, one each.
  ASSERT_EQ(table.upshifts.size(), forward.size() - 1);
  for (std::size_t k = 0; k + 1 < forward.size(); ++k) {
    EXPECT_EQ(table.upshifts[k].from, forward[k]);
    EXPECT_EQ(table.upshifts[k].to, forward[k + 1]);
    EXPECT_EQ(table.upshifts[k].kind(), "up");
    EXPECT_EQ(table.nextGearUp(forward[k]), forward[k + 1]);
  }
  EXPECT_EQ(table.nextGearUp(forward.back()), -1);
}

INSTANTIATE_TEST_SUITE_P(AllGearboxes, ShiftTableTest, ::testing::ValuesIn(testing::allGearboxFiles()),
                         testing::fileParameterName<::testing::TestParamInfo<std::string>>);

// Two gears with one ratio (here a second name for gear 7's elements) are no shift: the pair
// is listed with the reason, both ways, and every other pair stays a direct shift.
TEST(ShiftTable, GearsWithTheSameRatioAreNotADirectShift) {
  Gearbox box = loadGearbox(testing::referenceGearbox());
  Gear twin = box.gears[box.findGear("7")];
  twin.name = "7b";
  box.gears.push_back(twin);
  const GearboxModel model(box);
  const GearTable& table = model.gearTable();
  ASSERT_EQ(table.indirect.size(), 2u);
  EXPECT_NE(table.whyNotAShift(box, "7", "7b").find("have the same ratio"), std::string::npos);
  EXPECT_NE(table.whyNotAShift(box, "7b", "7").find("nothing to shift"), std::string::npos);
  EXPECT_EQ(table.findShift(box, "7", "7b"), nullptr);
  EXPECT_EQ(table.whyNotAShift(box, "6", "7b"), "");
  ASSERT_NE(table.findShift(box, "6", "7b"), nullptr);
  EXPECT_EQ(table.shifts.size(), 10u * 9u - 2u);
}

}  // namespace
}  // namespace atshift
