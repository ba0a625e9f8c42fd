// atshift ratios GEARBOX [--json]: per gear the engaged elements, the ratio, the step to the
// next gear and the element torques per unit input torque.
#include <cstdio>
#include <iostream>
#include <string>

#include "atshift/gearbox/gear_table.hpp"
#include "atshift/gearbox/gearbox_model.hpp"
#include "atshift/formats/gearbox_loader.hpp"
#include "atshift/io/json_writer.hpp"
#include "commands.hpp"

namespace atshift::cli {
namespace {

struct RatiosOptions {
  std::string gearbox;
  bool json = false;
};

std::string engagedList(const Gearbox& gearbox, int gear, const char* separator) {
  std::string out;
  for (int e : gearbox.gears[gear].engaged) out += (out.empty() ? "" : separator) + gearbox.elements[e].name;
  return out;
}

void printJson(const Gearbox& gearbox, const GearTable& table) {
  JsonWriter json(std::cout);
  json.beginObject().key("gearbox").value(gearbox.name).key("file").value(gearbox.source_file);
  json.key("gears").beginArray();
  for (const GearEntry& entry : table.gears) {
    const Gear& gear = gearbox.gears[entry.gear];
    json.beginObject().key("name").value(gear.name).key("engaged").beginArray();
    for (int e : gear.engaged) json.value(gearbox.elements[e].name);
    json.endArray().key("ratio").value(entry.kinematics.ratio);
    const double step = table.stepToNext(entry.gear);
    json.key("step");
    if (step != 0.0) json.value(step); else json.null();
    json.key("element_torques").beginObject();
    for (std::size_t l = 0; l < gear.engaged.size(); ++l)
      json.key(gearbox.elements[gear.engaged[l]].name).value(entry.statics.element_torques[l]);
    json.endObject().key("output_torque").value(entry.statics.output_torque).endObject();
  }
  json.endArray().endObject();
}

void printTable(const Gearbox& gearbox, const GearTable& table) {
  std::printf("%s\n", gearbox.name.c_str());
  std::printf("%-6s %-14s %9s %7s  %s\n", "gear", "engaged", "ratio", "step",
              "element torque per unit input torque");
  for (const GearEntry& entry : table.gears) {
    const Gear& gear = gearbox.gears[entry.gear];
    const double step = table.stepToNext(entry.gear);
    char step_text[16] = "-";
    if (step != 0.0) std::snprintf(step_text, sizeof step_text, "%.3f", step);
    std::string torques;
    for (std::size_t l = 0; l < gear.engaged.size(); ++l) {
      char cell[64];
      std::snprintf(cell, sizeof cell, "%s%s %+.4f", l ? "  " : "",
                    gearbox.elements[gear.engaged[l]].name.c_str(), entry.statics.element_torques[l]);
      torques += cell;
    }
    std::printf("%-6s %-14s %9.4f %7s  %s\n", gear.name.c_str(), engagedList(gearbox, entry.gear, " ").c_str(),
                entry.kinematics.ratio, step_text, torques.c_str());
  }
}

}  // namespace

void registerRatios(CLI::App& app, Action& run) {
  auto options = std::make_shared<RatiosOptions>();
  CLI::App* command = app.add_subcommand("ratios", "Gear ratios, steps and element torques of a gearbox");
  command->add_option("GEARBOX", options->gearbox, "gearbox file (atshift-gearbox/1)")->required();
  command->add_flag("--json", options->json, "write JSON (full precision) instead of a table");
  command->callback([options, &run] {
    run = [options] {
      const GearboxModel model(loadGearbox(options->gearbox));
      if (options->json) printJson(model.gearbox(), model.gearTable()); else printTable(model.gearbox(), model.gearTable());
      return kExitOk;
    };
  });
}

}  // namespace atshift::cli
