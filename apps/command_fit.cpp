// atshift fit GEARBOX --ratios r1,r2,...: the set ratios alpha that best reproduce the given
// gear ratios (docs/model.md §7), the residuals, and optionally the fitted gearbox file.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "atshift/core/input_error.hpp"
#include "atshift/formats/gearbox_loader.hpp"
#include "atshift/formats/gearbox_writer.hpp"
#include "atshift/gearbox/ratio_fit.hpp"
#include "atshift/io/atomic_file.hpp"
#include "atshift/io/json_writer.hpp"
#include "commands.hpp"

namespace atshift::cli {
namespace {

struct FitOptions {
  std::string gearbox;
  std::vector<double> ratios;
  std::string out;
  double ring_radius = 0.1;
  bool json = false;
};

int fit(const FitOptions& options) {
  checkOption(options.ring_radius, "--ring-radius", {0.0, false, 10.0, "m"});  // as the loader's radii
  const Gearbox gearbox = loadGearbox(options.gearbox);
  if (static_cast<int>(options.ratios.size()) != gearbox.numGears())
    throw InputError("command line", 0, "--ratios",
                     "expected " + std::to_string(gearbox.numGears()) +
                         " ratios (one per gear, in file order), got " + std::to_string(options.ratios.size()));
  Eigen::VectorXd target(gearbox.numGears());
  for (int g = 0; g < gearbox.numGears(); ++g) {
    const double r = options.ratios[g];
    // Gear ratios are of order 0.3 to 20. Below 1e-3 in magnitude (a denormal, say) the
    // relative residual 1/r overflows and no start of the fit has a finite cost.
    if (!std::isfinite(r) || !(std::abs(r) >= 1e-3 && std::abs(r) <= 1e3))
      throw InputError("command line", 0, "--ratios",
                       "ratio of gear " + gearbox.gears[g].name +
                           " must be a finite number between 0.001 and 1000 in magnitude, got " + numberText(r));
    target[g] = r;
  }
  RatioFitResult result;
  try {
    result = fitSetRatios(gearbox, target);
  } catch (const std::invalid_argument& e) {
    // Every start left the set ratios where some gear has no finite ratio: a solver outcome.
    std::cerr << "atshift: fit of " << options.gearbox << " did not converge: " << e.what() << '\n';
    return kExitNotConverged;
  }

  Gearbox fitted = withSetRatios(gearbox, result.alpha);
  for (int j = 0; j < fitted.numGearsets(); ++j)
    if (gearbox.gearsets[j].given_as_teeth) {
      fitted.gearsets[j].ring_radius = options.ring_radius;
      fitted.gearsets[j].sun_radius = result.alpha[j] * options.ring_radius;
    }

  if (options.json) {
    JsonWriter json(std::cout);
    json.beginObject().key("gearbox").value(gearbox.name).key("converged").value(result.converged);
    json.key("rms_relative_residual").value(result.rms_relative).key("alpha").beginObject();
    for (int j = 0; j < gearbox.numGearsets(); ++j) json.key(gearbox.gearsets[j].name).value(result.alpha[j]);
    json.endObject().key("gears").beginArray();
    for (int g = 0; g < gearbox.numGears(); ++g)
      json.beginObject().key("name").value(gearbox.gears[g].name).key("target").value(target[g])
          .key("fitted").value(result.fitted[g]).key("relative_residual").value(result.relative_residuals[g]).endObject();
    json.endArray().endObject();
  } else {
    std::printf("%s: fit of %d set ratios to %d gear ratios (%s)\n", gearbox.name.c_str(),
                gearbox.numGearsets(), gearbox.numGears(), result.converged ? "converged" : "NOT converged");
    for (int j = 0; j < gearbox.numGearsets(); ++j)
      std::printf("  %-6s alpha = %.6f\n", gearbox.gearsets[j].name.c_str(), result.alpha[j]);
    std::printf("  %-6s %10s %10s %12s\n", "gear", "target", "fitted", "residual");
    for (int g = 0; g < gearbox.numGears(); ++g)
      std::printf("  %-6s %10.4f %10.4f %+11.3e\n", gearbox.gears[g].name.c_str(), target[g], result.fitted[g],
                  result.relative_residuals[g]);
    std::printf("  rms relative residual %.3e\n", result.rms_relative);
  }
  if (!options.out.empty()) {
    std::string header = "Fitted by atshift fit from " + options.gearbox + " to the ratios";
    for (double r : options.ratios) header += " " + JsonWriter::number(r);
    header += "\nrms relative residual " + JsonWriter::number(result.rms_relative);
    const std::string text = gearboxToYaml(fitted, header);
    parseGearbox(text, options.out);  // the written file must itself be valid
    writeFileAtomically(options.out, text);
    if (!options.json) std::printf("  wrote %s\n", options.out.c_str());
  }
  return kExitOk;
}

}  // namespace

void registerFit(CLI::App& app, Action& run) {
  auto options = std::make_shared<FitOptions>();
  CLI::App* command = app.add_subcommand("fit", "Fit the set ratios of a gearbox to given gear ratios");
  command->add_option("GEARBOX", options->gearbox, "gearbox file giving the topology")->required();
  command->add_option("--ratios", options->ratios, "gear ratios in file order, comma separated")
      ->required()->delimiter(',');
  command->add_option("--out", options->out, "write the fitted gearbox file here");
  command->add_option("--ring-radius", options->ring_radius,
                      "ring radius [m] written for sets the input gave by tooth counts (default 0.1)");
  command->add_flag("--json", options->json, "write JSON instead of a table");
  command->callback([options, &run] { run = [options] { return fit(*options); }; });
}

}  // namespace atshift::cli
