// `mechsynth synth MODEL --target T.csv --method M [--network NET] [--out FIT.linkage]
// [--svg FIT.svg] [--json FIT.json]`: the mechanism whose first output point
// follows the target (synth/synthesis/synthesis.hpp).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "apps/cognate_files.hpp"
#include "apps/commands.hpp"
#include "apps/search_options.hpp"
#include "apps/parameter_values.hpp"
#include "apps/overlay_svg.hpp"
#include "apps/view_scene.hpp"
#include "apps/view_solutions.hpp"
#include "mechsynth/multibody/format/linkage_format.hpp"
#include "mechsynth/common/atomic_file.hpp"
#include "mechsynth/common/bounded_read.hpp"
#include "mechsynth/synth/synthesis/cognates.hpp"
#include "mechsynth/synth/synthesis/distinct_mechanisms.hpp"
#include "mechsynth/synth/synthesis/path_index.hpp"
#include "mechsynth/synth/synthesis/standard_errors.hpp"
#include "mechsynth/synth/synthesis/synthesis.hpp"

namespace mechsynth::apps {

namespace {

struct SynthCommand {
  std::string model, target, surrogate, index, method, out, svg, json, cognates, view;  // method: hybrid, global for a path without a network
  std::vector<std::string> vars, bounds, start;
  synth::SolverOptions opt;
  double tol = 1e-9;
  std::string timing;  ///< "free", "given" or empty: free exactly when the target has no column t
  std::vector<std::string> require;  ///< "grashof-crank"
};

nlohmann::json summaryJson(const synth::SynthesisResult& r, const multibody::Model& m) {
  nlohmann::json j{{"method", r.method},          {"algorithm", r.algorithm}, {"objective", r.objective},
                   {"rmse_mm", r.rmse},           {"singular", r.singular},   {"simulator_calls", r.simulator_calls},
                   {"points_reached", r.reached},
                   {"wall_s", r.wall_s},          {"termination", r.termination},
                   {"stop", synth::synthesisStopName(r.stop)}, {"sse", r.sse}};
  if (!r.instants.empty()) j["instants_s"] = r.instants, j["order_excess_s"] = r.order_excess;
  if (r.singular) j["singular_cause"] = r.singular_cause;
  for (int k = 0; k < m.np(); ++k) j["parameters"][m.parameters()[static_cast<size_t>(k)].name] = r.parameters[static_cast<size_t>(k)];
  return j;
}

nlohmann::json defectsJson(const synth::PathDefects& d) {
  nlohmann::json j{{"order_ok", d.order_ok}, {"order_excess_s", d.order_excess}, {"circuit_ok", d.circuit_ok},
                   {"warnings", d.warnings()}};
  if (d.grashof) j["grashof_class"] = *d.grashof, j["grashof_crank_rocker"] = d.grashof_crank;
  if (d.grashof_margin) j["grashof_margin"] = *d.grashof_margin;
  if (d.min_transmission_deg) j["min_transmission_deg"] = *d.min_transmission_deg;
  return j;
}

// A four-bar design's two cognates: name, whether it keeps the timing, its fixed pivots. Empty without cognates.
nlohmann::json cognatesJson(const multibody::Model& m, const std::vector<double>& p) {
  nlohmann::json out = nlohmann::json::array();
  try {
    for (const synth::Cognate& g : synth::fourBarCognates(m, p)) {
      nlohmann::json pivots = nlohmann::json::array();
      for (const auto& v : synth::fixedPivots(g.model, p)) pivots.push_back({v.x(), v.y()});
      out.push_back({{"name", g.name}, {"timed", g.timed}, {"fixed_pivots", pivots}});
    }
  } catch (const std::invalid_argument&) {
    // not a four-bar, or a degenerate cognate at p
  }
  return out;
}

// What is legal but suspect in a result: a variable on its bound (the best
// design may lie beyond it) and a fit far from the target (a misfit of more
// than 5 % of the target's size is no design a user asked for).
std::vector<std::string> resultWarnings(const multibody::Model& m, const synth::DesignSpace& d,
                                        const synth::TargetPoints& target, const synth::SynthesisResult& r) {
  std::vector<std::string> w;
  for (size_t k = 0; k < d.index.size(); ++k) {
    const std::string& name = m.parameters()[static_cast<size_t>(d.index[k])].name;
    const double width = d.upper[k] - d.lower[k], v = r.design[k];
    const bool low = v <= d.lower[k] + 1e-6 * width, high = v >= d.upper[k] - 1e-6 * width;
    if (!low && !high) continue;
    std::ostringstream os;
    os << name << " = " << v << " ends on its " << (low ? "lower" : "upper") << " bound of [" << d.lower[k] << ", "
       << d.upper[k] << "]: the best design may lie beyond it (--bound " << name << "=LO:HI)";
    w.push_back(os.str());
  }
  const auto [xlo, xhi] = std::minmax_element(target.x.begin(), target.x.end());
  const auto [ylo, yhi] = std::minmax_element(target.y.begin(), target.y.end());
  const double size = std::hypot(*xhi - *xlo, *yhi - *ylo);
  if (!r.singular && size > 0 && r.rmse > 0.05 * size) {
    std::ostringstream os;
    os.precision(3);
    os << "the fit is far from the target: RMSE " << r.rmse << " " << m.lengthUnit() << ", " << 100 * r.rmse / size
       << " % of the target's size";
    w.push_back(os.str());
  }
  return w;
}

// The design variable that names parameter `name` (for --bound, --start): its place in d.
size_t designVariable(const multibody::Model& model, const synth::DesignSpace& d, const std::string& name,
                      const std::string& option, const std::string& given) {
  const int k = parameterIndex(model, name, option);
  const auto it = std::find(d.index.begin(), d.index.end(), k);
  if (it == d.index.end()) throw ExitError(2, option + " " + given + ": not a design variable");
  return static_cast<size_t>(it - d.index.begin());
}

// The design variables (--vars), their bounds (--bound) and the start (--start, into c.opt).
synth::DesignSpace designOf(const multibody::Model& model, SynthCommand& c) {
  synth::DesignSpace d = synth::DesignSpace::all(model);
  if (!c.vars.empty()) {
    synth::DesignSpace sub;
    sub.base = d.base;
    for (const auto& v : c.vars) {
      const auto k = static_cast<size_t>(parameterIndex(model, v, "--vars"));
      sub.index.push_back(static_cast<int>(k)), sub.lower.push_back(d.lower[k]), sub.upper.push_back(d.upper[k]);
    }
    d = sub;
  }
  for (const auto& b : c.bounds) {  // NAME=LO:HI
    const auto eq = b.find('='), colon = b.find(':', eq == std::string::npos ? 0 : eq);
    if (eq == std::string::npos || colon == std::string::npos) throw ExitError(2, "--bound " + b + ": expected NAME=LO:HI");
    const size_t i = designVariable(model, d, b.substr(0, eq), "--bound", b);
    d.lower[i] = parseNumber(b.substr(eq + 1, colon - eq - 1), "--bound"), d.upper[i] = parseNumber(b.substr(colon + 1), "--bound");
    if (!(d.lower[i] < d.upper[i])) throw ExitError(2, "--bound " + b + ": the lower bound must be below the upper");
  }
  if (c.start.empty()) return d;
  std::vector<double> x = d.centre();
  for (const auto& s : c.start) {
    const auto eq = s.find('=');
    if (eq == std::string::npos) throw ExitError(2, "--start " + s + ": expected NAME=VALUE");
    const size_t i = designVariable(model, d, s.substr(0, eq), "--start", s);
    x[i] = parseNumber(s.substr(eq + 1), "--start");
    if (x[i] < d.lower[i] || x[i] > d.upper[i]) {
      std::ostringstream msg;
      msg << "--start " << s << ": outside the bounds [" << d.lower[i] << ", " << d.upper[i] << "] of '"
          << s.substr(0, eq) << "' (--bound NAME=LO:HI moves them)";
      throw ExitError(2, msg.str());
    }
  }
  c.opt.start = x;
  return d;
}

// The target file, its timing as --timing asks, with a note for what it took or left.
synth::TargetPoints targetOf(const multibody::Model& model, const SynthCommand& c) {
  synth::TargetPoints target = synth::readTarget(c.target, &model.span());
  if (!target.point.empty())
    std::cerr << "note: the target is point " << target.point << " of " << c.target << " (its columns " << target.point
              << ".x, " << target.point << ".y)\n";
  if (!target.timed && !target.ignored.empty()) {  // a time column under another name would make it a path
    std::cerr << "note: " << c.target << " has no column t (or time), so its points are a path whose timing is free;"
              << " its other columns are ignored:";
    for (const auto& name : target.ignored) std::cerr << " '" << name << "'";
    std::cerr << "\n";
  }
  if (c.timing == "free" && target.timed) target.t.clear(), target.timed = false;  // the path alone
  if (c.timing == "given" && !target.timed)
    throw ExitError(2, c.target + ": --timing given needs a column t (the target has x and y only)");
  return target;
}

// The inverses given (--network, --index) and the method: the hybrid with one, the global search without.
struct Inverses {
  std::optional<surrogate::SurrogateModel> net;
  std::optional<synth::PathIndex> index;
  synth::Method method = synth::Method::Global;
};

Inverses inversesOf(const SynthCommand& c) {
  Inverses v;
  try {
    if (!c.surrogate.empty()) v.net = surrogate::loadModel(c.surrogate);
    if (!c.index.empty()) v.index = synth::loadPathIndex(c.index);
    v.method = synth::parseMethod(!c.method.empty() ? c.method : v.net || v.index ? "hybrid" : "global");
  } catch (const std::exception& e) {
    throw ExitError(2, e.what());
  }
  if (c.method.empty() && !v.net && !v.index)
    std::cerr << "note: no network (--network) or path index (--index): the global search (--method global)\n";
  return v;
}

// The --solutions list on stdout, each with its defects and cognates; the same as JSON.
nlohmann::json printSolutions(const multibody::Model& model, const synth::DesignSpace& d,
                              const synth::SynthesisResult& r, int asked) {
  nlohmann::json solutions = nlohmann::json::array();
  std::cout << "  the " << r.solutions.size() << " best distinct designs found (of " << asked << " asked):\n";
  for (size_t k = 0; k < r.solutions.size(); ++k) {
    const synth::Solution& s = r.solutions[k];
    const synth::PathDefects sd = synth::pathDefects(model, s.parameters, 0.0);
    std::cout << "  " << k + 1 << ". RMSE " << s.rmse << " " << model.lengthUnit() << " (" << s.descents
              << (s.descents == 1 ? " descent" : " descents") << " ended there); " << sd.text() << "\n     ";
    nlohmann::json js{{"rmse", s.rmse}, {"descents", s.descents}, {"defects", defectsJson(sd)}};
    for (size_t i = 0; i < d.index.size(); ++i) {
      const std::string& name = model.parameters()[static_cast<size_t>(d.index[i])].name;
      std::cout << ' ' << name << " = " << s.design[i];
      js["parameters"][name] = s.design[i];
    }
    if (!s.instants.empty()) js["instants_s"] = s.instants;
    std::cout << "\n";
    if (const auto cognates = cognatesJson(model, s.parameters); !cognates.empty()) {
      std::cout << "     its cognates:";
      for (const auto& g : cognates) {
        std::cout << " " << g["name"].get<std::string>() << " (fixed pivots";
        for (const auto& v : g["fixed_pivots"]) std::cout << " (" << v[0].get<double>() << ", " << v[1].get<double>() << ")";
        std::cout << (g["timed"].get<bool>() ? "; keeps the timing)" : "; driven by its coupler)");
      }
      std::cout << "\n";
      js["cognates"] = cognates;
    }
    solutions.push_back(js);
  }
  return solutions;
}

// The target's instants: its t column, or for a path the instants the fit found (empty without either).
std::vector<double> targetInstants(const synth::TargetPoints& target, const synth::SynthesisResult& r) {
  return !target.timed && r.instants.size() == target.size() ? r.instants : target.t;
}

// "WHAT: RMSE 0.0123 mm", a design's label in the pictures and pages.
std::string fitLabel(const multibody::Model& model, const std::string& what, double rmse) {
  std::ostringstream s;
  s.precision(3);
  s << what << ": RMSE " << rmse << " " << model.lengthUnit();
  return s.str();
}

// The target and the result (and the other solutions) in the plane, the
// achieved paths densely; against time as well where the target's points
// have instants (given, or found by a free-timing fit).
void writeOverlay(const multibody::Model& model, const synth::TargetPoints& target, const synth::SynthesisResult& r,
                  int asked, const std::string& path) {
  Curve t{"target", Eigen::MatrixXd(static_cast<Eigen::Index>(target.size()), 2), -1, targetInstants(target, r)};
  for (size_t k = 0; k < target.size(); ++k) t.points(static_cast<Eigen::Index>(k), 0) = target.x[k], t.points(static_cast<Eigen::Index>(k), 1) = target.y[k];
  multibody::Simulator sim(model, {});
  auto curve = [&](const std::string& label, const std::vector<double>& p) {
    const multibody::SimulationResult run = sim.run(p);
    return Curve{label, run.points.leftCols(2), -1, std::vector<double>(run.t.data(), run.t.data() + run.t.size())};
  };
  std::vector<Curve> curves{curve("synthesised", r.parameters)};
  for (size_t k = 1; asked > 1 && k < r.solutions.size(); ++k)
    curves.push_back(curve(fitLabel(model, "design " + std::to_string(k + 1), r.solutions[k].rmse), r.solutions[k].parameters));
  std::ostringstream title;
  title << r.method << ": RMSE " << r.rmse << " " << model.lengthUnit();
  common::writeFileAtomically(path, !t.t.empty() ? timedOverlay(title.str(), t, target.dense, curves, model.lengthUnit())
                                                 : trajectoryOverlay(title.str(), t, target.dense, curves, model.lengthUnit()));
}

// The result's motion animated with the target, beside its cognates and the
// other solutions asked for (each with its own), on one clock (view_solutions.hpp).
void writeView(const multibody::Model& model, const synth::TargetPoints& target, const synth::SynthesisResult& r,
               int asked, const std::string& model_path, const std::string& path) {
  std::vector<std::vector<double>> designs{r.parameters};
  std::vector<std::string> labels{fitLabel(model, r.method, r.rmse)};
  for (size_t k = 1; asked > 1 && k < r.solutions.size(); ++k)
    designs.push_back(r.solutions[k].parameters),
        labels.push_back(fitLabel(model, "design " + std::to_string(k + 1), r.solutions[k].rmse));
  std::vector<std::vector<synth::Cognate>> cognates;
  const auto drawn = designsWithCognates(model, designs, labels, cognates);
  const std::string title = std::filesystem::path(model_path).filename().string() + ", " + labels[0];
  common::writeFileAtomically(path, mechanismsPage(title, drawn, targetJson(targetInstants(target, r), target.x, target.y)));
}

int runSynth(SynthCommand& c) {
  requireValidSearch(c.opt);
  // the text kept: --out writes it back with the fitted values
  const std::string source = common::readFileBounded(c.model, common::kLinkageFileBudget, "linkage file");
  const multibody::Model model = multibody::parseLinkage(source, c.model);
  const synth::DesignSpace d = designOf(model, c);
  const synth::TargetPoints target = targetOf(model, c);
  const Inverses inv = inversesOf(c);
  std::unique_ptr<synth::TrajectoryObjective> f;
  synth::SynthesisResult r;
  try {
    f = std::make_unique<synth::TrajectoryObjective>(model, d, target, c.tol);
    f->require(requirementsOf(c.require));
    r = synth::synthesise(*f, inv.method, c.opt, inv.net ? &*inv.net : nullptr, inv.index ? &*inv.index : nullptr);
  } catch (const std::invalid_argument& e) {
    throw ExitError(2, e.what());
  }
  std::cout << r.briefReport() << "\n";
  std::cout << "  SSE " << r.sse << " " << model.lengthUnit() << "^2\n";
  // a timed fit: each variable with its standard error from the exact Jacobian
  const auto errors = r.singular ? std::nullopt : synth::standardErrors(*f, r.design);
  for (size_t k = 0; k < d.index.size(); ++k) {
    std::cout << "  " << model.parameters()[static_cast<size_t>(d.index[k])].name << " = " << r.design[k];
    if (errors) std::cout << " +- " << (*errors)[k] << " (standard error)";
    std::cout << "\n";
  }
  if (!r.instants.empty()) {
    std::cout << "  instants [s]:";
    for (double t : r.instants) std::cout << ' ' << t;
    std::cout << "\n";
  }
  const synth::PathDefects defects = synth::pathDefects(model, r.parameters, r.order_excess);
  std::cout << "  defects: " << defects.text() << "\n";
  for (const auto& w : defects.warnings()) std::cout << "  warning: " << w << "\n";
  const std::vector<std::string> suspect = resultWarnings(model, d, target, r);
  for (const auto& w : suspect) std::cout << "  warning: " << w << "\n";
  const nlohmann::json solutions = c.opt.solutions > 1 ? printSolutions(model, d, r, c.opt.solutions) : nlohmann::json::array();
  if (!c.out.empty()) {
    // The user's file with the parameters' new values; whole from the model where that cannot read back.
    const auto kept = multibody::rewriteParameterValues(source, c.model, model, r.parameters);
    common::writeFileAtomically(c.out, kept ? *kept : multibody::writeLinkage(model, r.parameters));
  }
  if (!c.cognates.empty()) {
    writeCognateFiles(model, r.parameters, c.cognates, std::cout);
    // the other solutions' beside them, one folder each
    for (size_t k = 1; c.opt.solutions > 1 && k < r.solutions.size(); ++k)
      writeCognateFiles(model, r.solutions[k].parameters,
                        (std::filesystem::path(c.cognates) / ("solution_" + std::to_string(k + 1))).string(), std::cout);
  }
  if (!c.json.empty()) {
    nlohmann::json j = summaryJson(r, model);
    j["defects"] = defectsJson(defects);
    j["warnings"] = suspect;
    if (errors)
      for (size_t k = 0; k < d.index.size(); ++k)
        j["standard_errors"][model.parameters()[static_cast<size_t>(d.index[k])].name] = (*errors)[k];
    if (!solutions.empty()) j["solutions"] = solutions;
    common::writeFileAtomically(c.json, j.dump(1) + "\n");
  }
  if (!c.svg.empty()) writeOverlay(model, target, r, c.opt.solutions, c.svg);
  if (!c.view.empty()) writeView(model, target, r, c.opt.solutions, c.model, c.view);
  return r.singular ? 3 : 0;
}

}  // namespace

void addSynthCommand(CLI::App& app) {
  auto c = std::make_shared<SynthCommand>();
  auto* cmd = app.add_subcommand("synth", "find the dimensions whose output point follows a target trajectory");
  cmd->add_option("model", c->model, "linkage file (its parameters' ranges bound the design)")->required();
  cmd->add_option("--target", c->target, "CSV with columns t,x,y (or t,P.x,P.y as simulate --csv writes): a dense "
                  "trajectory or precision points; x,y alone: a path, its timing free")->required();
  cmd->add_option("--method", c->method, "surrogate, local, derivative-free, global or hybrid (default: hybrid with --network or --index, global without)");
  cmd->add_option("--network", c->surrogate, "trained network for surrogate and hybrid: of `mechsynth train` for a timed target, of `mechsynth train-paths` for a path");
  addOldSpelling(cmd, "--surrogate", "--network", c->surrogate);
  cmd->add_option("--index", c->index, "path index of `mechsynth index-paths` for surrogate and hybrid on a path: its nearest designs as starts");
  cmd->add_option("--algorithm", c->opt.algorithm, "NLopt algorithm (LD_SLSQP, LD_LBFGS, LD_MMA, LN_BOBYQA, LN_SBPLX, GN_CRS2_LM, GN_ISRES, G_MLSL_LDS)");
  cmd->add_option("--vars", c->vars, "design variables (default: every parameter)")->delimiter(',');
  cmd->add_option("--bound", c->bounds, "NAME=LO:HI, instead of the file's range (repeatable)");
  cmd->add_option("--start", c->start, "NAME=VALUE for the local methods (default: the centre of the bounds)");
  cmd->add_option("--seed", c->opt.seed, "seed of the stochastic global methods");
  addSearchOptions(cmd, c->opt);
  cmd->add_option("--rtol", c->tol, "IDAS rtol of the objective (atol: rtol times the model's size)")->check(CLI::PositiveNumber);
  addOldSpelling(cmd, "--tol", "--rtol", c->tol)->check(CLI::PositiveNumber);
  addRequireOption(cmd, c->require);
  cmd->add_option("--timing", c->timing,
                  "given (the target's t column) or free (each point's instant found with the design, in order within "
                  "one cycle of the model's span); default: free exactly when the target has no t column")
      ->check(CLI::IsMember({"given", "free"}));
  cmd->add_option("--out", c->out, "write the found mechanism as a linkage file");
  cmd->add_option("--cognates", c->cognates, "a four-bar: write the result's two cognates (cognate_left.linkage, "
                  "cognate_right.linkage, the one that keeps the timing) into this folder; with --solutions, each "
                  "further solution's into DIR/solution_K");
  cmd->add_option("--svg", c->svg, "overlay of target and achieved trajectories");
  cmd->add_option("--view", c->view, "the result's motion with the target, as an animated page (see mechsynth view)");
  cmd->add_option("--json", c->json, "summary (method, parameters, rmse_mm, objective, simulator_calls, wall_s, termination)");
  cmd->callback([c] {
    const int rc = runSynth(*c);
    if (rc != 0) throw CLI::RuntimeError(rc);
  });
}

}  // namespace mechsynth::apps
