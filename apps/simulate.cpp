// `mechsynth simulate MODEL [--set NAME=VALUE]... [--csv PATH] [--json PATH]
// [--svg PATH] [--sensitivities] [--check-derivatives]`
#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>
#include <memory>

#include "apps/commands.hpp"
#include "apps/parameter_values.hpp"
#include "mechsynth/common/atomic_file.hpp"
#include "apps/simulation_report.hpp"
#include "mechsynth/multibody/analysis/derivative_check.hpp"
#include "mechsynth/multibody/format/linkage_format.hpp"
#include "mechsynth/multibody/integrator/simulator.hpp"

namespace mechsynth::apps {

namespace {

struct SimulateOptions {
  std::string model;
  std::vector<std::string> sets;
  std::string csv, json, svg;
  bool sensitivities = false;
  bool check_derivatives = false;
  int ghosts = 6;
  double rtol = 0, atol = 0;  // 0: the analysis's default
};

int runSimulate(const SimulateOptions& o) {
  using namespace mechsynth::multibody;
  const Model model = loadLinkage(o.model);
  const std::vector<double> p = parameterValues(model, o.sets);
  SimulatorOptions so;
  so.rtol = o.rtol;
  so.atol = o.atol;
  so.sensitivities = o.sensitivities && model.np() > 0;
  if (o.sensitivities && model.np() == 0) std::cerr << "note: the model has no parameters; no sensitivities\n";
  if (!model.redundantRows().empty()) {
    std::cerr << "note: redundant constraints left out of the solve (they hold along the motion):";
    for (int row : model.redundantRows()) std::cerr << ' ' << model.constraintName(row);
    std::cerr << "; the reactions of such a set are its split of least norm\n";
  }
  Simulator sim(model, so);
  const SimulationResult r = sim.run(p);
  // Whatever was computed is written, even when the run ended early.
  if (!o.csv.empty()) writeSimulationCsv(o.csv, model, r);
  if (!o.json.empty()) common::writeFileAtomically(o.json, simulationJson(model, p, r).dump(1) + "\n");
  if (!o.svg.empty()) common::writeFileAtomically(o.svg, mechanismSvg(model, p, r, o.ghosts));
  for (const auto& ps : r.summary.passages) {
    std::cerr << "note: a singular configuration passed in the damped form from t = " << ps.t_enter << " to "
              << ps.t_leave << " s (smallest singular value " << ps.smallest << "); nearly dependent there:";
    for (size_t k = 0; k < ps.rows.size() && k < 3; ++k) std::cerr << (k ? ", " : " ") << ps.rows[k];
    if (ps.rows.size() > 3) std::cerr << " and " << ps.rows.size() - 3 << " more";
    std::cerr << '\n';
  }
  std::cerr << r.summary.briefReport() << '\n';
  if (o.check_derivatives) {
    if (model.np() == 0) throw ExitError(2, "--check-derivatives: the model has no parameters");
    const DerivativeCheck d = checkDerivatives(model, p, so);
    std::cout << d.report() << '\n';
    if (!d.ok()) throw ExitError(3, "derivative check failed");
  }
  if (!r.summary.ok()) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.6g", r.summary.t_end);
    std::ostringstream msg;  // (a stream: GCC 12 -Wrestrict false positive on "..." + string, bug 105651)
    msg << "numerical failure at t = " << buf << " s";
    if (!r.summary.driver_positions.empty()) {
      msg << " (";
      for (size_t d = 0; d < r.summary.driver_positions.size(); ++d) {
        const bool slide = r.summary.driver_slides[d];
        const double a = r.summary.driver_positions[d];
        msg << (d ? ", " : "") << (slide ? "driver slide " : "driver angle ") << std::to_string(slide ? a : a * 180.0 / M_PI)
            << (slide ? "" : " deg");
      }
      msg << ")";
    }
    throw ExitError(3, msg.str() + ": " + r.summary.cause);
  }
  return 0;
}

}  // namespace

void addSimulateCommand(CLI::App& app) {
  auto o = std::make_shared<SimulateOptions>();
  auto* cmd = app.add_subcommand("simulate", "simulate a linkage file; CSV, JSON and SVG results");
  cmd->add_option("model", o->model, "linkage file")->required();
  cmd->add_option("--set", o->sets, "parameter value NAME=VALUE (repeatable)");
  cmd->add_option("--csv", o->csv, "write the time series (t, points, bodies, sensitivities)");
  cmd->add_option("--json", o->json, "write the model and run summary, driver torques, energy");
  cmd->add_option("--svg", o->svg, "draw the mechanism and the traced output points");
  cmd->add_flag("--sensitivities", o->sensitivities, "also compute d(points)/d(parameters)");
  cmd->add_flag("--check-derivatives", o->check_derivatives, "compare the sensitivities with central differences of whole runs (at rtol 1e-11), each within the bound their own error allows");
  cmd->add_option("--ghosts", o->ghosts, "intermediate poses drawn in the SVG")->check(CLI::Range(0, 100));
  cmd->add_option("--rtol", o->rtol, "relative tolerance (default: 4e-9 for kinematic, 1e-9 for dynamic analysis)")->check(CLI::PositiveNumber);
  cmd->add_option("--atol", o->atol, "absolute tolerance on lengths [model length unit]; angles get it over the model's size (default: --rtol times the model's size)")->check(CLI::PositiveNumber);
  cmd->callback([o] { runSimulate(*o); });
}

}  // namespace mechsynth::apps
