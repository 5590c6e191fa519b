// `mechsynth cognates MODEL [--set NAME=VALUE]... --out DIR`: the other two
// four-bars that trace the model's coupler curve (synth/synthesis/cognates.hpp).
#include <filesystem>
#include <iostream>

#include "apps/cognate_files.hpp"
#include "apps/commands.hpp"
#include "apps/parameter_values.hpp"
#include "mechsynth/common/atomic_file.hpp"
#include "mechsynth/multibody/format/linkage_format.hpp"
#include "mechsynth/synth/synthesis/cognates.hpp"

namespace mechsynth::apps {

void writeCognateFiles(const multibody::Model& m, std::span<const double> p, const std::string& dir, std::ostream& out) {
  std::vector<synth::Cognate> cognates;
  try {
    cognates = synth::fourBarCognates(m, p);
  } catch (const std::invalid_argument& e) {
    throw ExitError(2, std::string("no cognates: ") + e.what());
  }
  std::filesystem::create_directories(dir);
  for (const synth::Cognate& c : cognates) {
    const std::string path = (std::filesystem::path(dir) / ("cognate_" + c.name + ".linkage")).string();
    common::writeFileAtomically(path, c.text);
    long reached = 0;
    const double dev = synth::traceDeviation(m, p, c.model, p, 1e-12, &reached);
    out << c.name << " cognate" << (c.timed ? " (keeps the timing: its crank turns with the original's)"
                                            : " (driven by its coupler, which turns with the original's crank)")
        << ": " << path << "\n  simulated, it follows the original's trajectory within " << dev << " "
        << m.lengthUnit() << " over " << reached << " of " << m.span().samples << " samples\n";
  }
}

namespace {

struct CognatesCommand {
  std::string model, out;
  std::vector<std::string> sets;
};

}  // namespace

void addCognatesCommand(CLI::App& app) {
  auto c = std::make_shared<CognatesCommand>();
  auto* cmd = app.add_subcommand("cognates", "the two other four-bars that trace a four-bar's coupler curve "
                                             "(Roberts-Chebyshev), as linkage files");
  cmd->add_option("model", c->model, "linkage file of a four-bar whose output point rides on the coupler")->required();
  cmd->add_option("--set", c->sets, "parameter value NAME=VALUE (repeatable)");
  cmd->add_option("--out", c->out, "folder for cognate_left.linkage and cognate_right.linkage")->required();
  cmd->callback([c] {
    const multibody::Model model = multibody::loadLinkage(c->model);
    writeCognateFiles(model, parameterValues(model, c->sets), c->out, std::cout);
  });
}

}  // namespace mechsynth::apps
