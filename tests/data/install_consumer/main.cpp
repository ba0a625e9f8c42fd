// A program outside the project that uses atshift through find_package(atshift).
#include <cstdio>
#include "atshift/gearbox/gear_table.hpp"
#include "atshift/formats/gearbox_loader.hpp"
int main(int, char** argv) {
  const atshift::Gearbox box = atshift::loadGearbox(argv[1]);
  const atshift::GearTable table = atshift::buildGearTable(box, atshift::assembleGearbox(box));
  std::printf("%s: gear 1 ratio %.4f\n", box.name.c_str(), table.gears[0].kinematics.ratio);
}
