// atshift check GEARBOX: validate and print a one-screen summary.
#include <cstdio>
#include <string>

#include "atshift/gearbox/gear_kinematics.hpp"
#include "atshift/gearbox/gearbox_model.hpp"
#include "atshift/formats/gearbox_loader.hpp"
#include "commands.hpp"

namespace atshift::cli {
namespace {

std::string bodyName(const Gearbox& gearbox, int body) {
  return body == kHousing ? "housing" : gearbox.bodies[body].name;
}

std::string names(const Gearbox& gearbox, const std::vector<int>& elements) {
  std::string out;
  for (int e : elements) out += (out.empty() ? "" : " ") + gearbox.elements[e].name;
  return out.empty() ? "-" : out;
}

int check(const std::string& path) {
  const GearboxModel model(loadGearbox(path));
  const Gearbox& gearbox = model.gearbox();
  const GearTable& table = model.gearTable();
  const LockAnalysis free_box = analyseLocks(gearbox, {});
  std::printf("%s: valid gearbox '%s'\n", path.c_str(), gearbox.name.c_str());
  std::printf("  input %s, output %s\n", bodyName(gearbox, gearbox.input).c_str(),
              bodyName(gearbox, gearbox.output).c_str());
  std::printf("  %d bodies:", gearbox.numBodies());
  for (const Body& body : gearbox.bodies) std::printf(" %s(%g)", body.name.c_str(), body.inertia);
  std::printf("\n  %d gearsets:\n", gearbox.numGearsets());
  for (const Gearset& set : gearbox.gearsets)
    std::printf("    %-4s %-13s sun %-8s ring %-8s carrier %-8s alpha %.4f\n", set.name.c_str(),
                set.type == GearsetType::Simple ? "simple" : "double-pinion",
                bodyName(gearbox, set.sun).c_str(), bodyName(gearbox, set.ring).c_str(),
                bodyName(gearbox, set.carrier).c_str(), set.alpha());
  std::printf("  %d shift elements:", gearbox.numElements());
  for (const ShiftElement& element : gearbox.elements)
    std::printf(" %s(%s %s%s%s, %g N·m)", element.name.c_str(),
                element.kind == ElementKind::Clutch ? "clutch" : "brake",
                bodyName(gearbox, element.first).c_str(), element.kind == ElementKind::Clutch ? "-" : "",
                element.kind == ElementKind::Clutch ? bodyName(gearbox, element.second).c_str() : "",
                element.capacity);
  std::printf("\n  degrees of freedom: %d with no element engaged, 1 in each of %d gears\n",
              free_box.degreesOfFreedom(), gearbox.numGears());
  std::printf("  gears:");
  for (const GearEntry& entry : table.gears)
    std::printf(" %s=%.4f", gearbox.gears[entry.gear].name.c_str(), entry.kinematics.ratio);
  std::printf("\n  %zu direct shifts (off-going -> on-coming, held; d = degrees of freedom of the inertia phase):\n",
              table.shifts.size());
  for (const Shift& shift : table.shifts)
    std::printf("    %-7s %-9s %s -> %s, held %s, d = %d\n",
                (gearbox.gears[shift.from].name + "-" + gearbox.gears[shift.to].name).c_str(), shift.kind().c_str(),
                names(gearbox, shift.off_going).c_str(), names(gearbox, shift.on_coming).c_str(),
                names(gearbox, shift.locked).c_str(), shift.degrees_of_freedom);
  if (table.indirect.empty()) {
    std::printf("  every ordered pair of forward gears is a direct shift\n");
  } else {
    std::printf("  %zu pairs of forward gears that are not a direct shift:\n", table.indirect.size());
    for (const IndirectPair& pair : table.indirect)
      std::printf("    %s-%s: %s\n", gearbox.gears[pair.from].name.c_str(), gearbox.gears[pair.to].name.c_str(),
                  pair.reason.c_str());
  }
  return kExitOk;
}

}  // namespace

void registerCheck(CLI::App& app, Action& run) {
  auto path = std::make_shared<std::string>();
  CLI::App* command = app.add_subcommand("check", "Validate a gearbox file and summarise it");
  command->add_option("GEARBOX", *path, "gearbox file (atshift-gearbox/1)")->required();
  command->callback([path, &run] { run = [path] { return check(*path); }; });
}

}  // namespace atshift::cli
