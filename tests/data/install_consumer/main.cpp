// A program outside the project that uses atshift through find_package(atshift).
#include <cstdio>
#include "atshift/formats/gearbox_loader.hpp"
#include "atshift/gearbox/gearbox_model.hpp"
int main(int, char** argv) {
  const auto model = atshift::GearboxModel::make(atshift::loadGearbox(argv[1]));
  const atshift::ReducedGearbox& first = model->reducedGearbox(model->gearbox().gears[0].engaged);
  std::printf("%s: gear 1 ratio %.4f, %d reduced bodies\n", model->gearbox().name.c_str(),
              model->gearTable().gears[0].kinematics.ratio, first.numReduced());
}
