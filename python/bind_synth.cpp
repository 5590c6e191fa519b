// Synthesis from Python: the design a method finds for a target (timed
// points or a path), as `mechsynth synth` finds it: the same objective,
// methods and options, the result with the standard errors of a timed fit.
// mechsynth.synth (synth.py) turns a CSV file or arrays into the target.
#include <pybind11/stl.h>

#include <cmath>
#include <map>
#include <optional>

#include "bindings.hpp"
#include "mechsynth/surrogate/model_file.hpp"
#include "mechsynth/synth/synthesis/path_index.hpp"
#include "mechsynth/synth/synthesis/standard_errors.hpp"
#include "mechsynth/synth/synthesis/synthesis.hpp"

namespace mechsynth::python {

using multibody::Model;

namespace {

using Bounds = std::map<std::string, std::pair<double, double>>;

int parameterOf(const Model& m, const std::string& name, const char* what) {
  if (const auto k = m.findParameter(name)) return static_cast<int>(k->value);
  throw py::value_error(std::string(what) + ": " + noSuch("parameter", name, m.parameterNames()));
}

// The design variables (default: every parameter in its range), their bounds and the start.
synth::DesignSpace designOf(const Model& m, const std::optional<std::vector<std::string>>& vars, const Bounds& bounds,
                            const std::map<std::string, double>& start, synth::SolverOptions& o) {
  synth::DesignSpace all = synth::DesignSpace::all(m), d;
  d.base = all.base;
  for (const auto& name : vars.value_or(m.parameterNames())) {
    const auto k = static_cast<size_t>(parameterOf(m, name, "vars"));
    d.index.push_back(static_cast<int>(k)), d.lower.push_back(all.lower[k]), d.upper.push_back(all.upper[k]);
  }
  auto variable = [&](const std::string& name, const char* what) {
    const int k = parameterOf(m, name, what);
    for (size_t i = 0; i < d.index.size(); ++i)
      if (d.index[i] == k) return i;
    throw py::value_error(std::string(what) + ": '" + name + "' is not a design variable");
  };
  for (const auto& [name, range] : bounds) {
    const size_t i = variable(name, "bounds");
    if (!(range.first < range.second))
      throw py::value_error("bounds: the lower bound of '" + name + "' must be below its upper");
    d.lower[i] = range.first, d.upper[i] = range.second;
  }
  if (start.empty()) return d;
  std::vector<double> x = d.centre();
  for (const auto& [name, value] : start) {
    const size_t i = variable(name, "start");
    if (!(value >= d.lower[i] && value <= d.upper[i]))
      throw py::value_error("start: '" + name + "' is outside its bounds (bounds= moves them)");
    x[i] = value;
  }
  o.start = x;
  return d;
}

py::dict solutionDict(const synth::Solution& s) {
  py::dict d;
  d["parameters"] = s.parameters, d["design"] = s.design, d["rmse"] = s.rmse, d["instants"] = s.instants;
  d["descents"] = s.descents, d["singular"] = s.singular;
  return d;
}

py::dict resultDict(const Model& m, const synth::DesignSpace& d, const synth::SynthesisResult& r,
                    const std::optional<std::vector<double>>& errors) {
  py::dict out, parameters, design, standard_errors;
  for (size_t k = 0; k < r.parameters.size(); ++k) parameters[py::str(m.parameters()[k].name)] = r.parameters[k];
  for (size_t k = 0; k < d.index.size(); ++k) {
    const auto& name = m.parameters()[static_cast<size_t>(d.index[k])].name;
    design[py::str(name)] = r.design[k];
    if (errors) standard_errors[py::str(name)] = (*errors)[k];
  }
  out["method"] = r.method, out["algorithm"] = r.algorithm, out["termination"] = r.termination;
  out["parameters"] = parameters, out["design"] = design;
  out["standard_errors"] = errors ? py::object(standard_errors) : py::none();
  out["rmse"] = r.rmse, out["sse"] = r.sse, out["score"] = r.score, out["length_unit"] = r.length_unit;
  out["singular"] = r.singular, out["singular_cause"] = r.singular_cause;
  out["points"] = r.points, out["reached"] = r.reached, out["instants"] = r.instants;
  out["simulator_calls"] = r.simulator_calls, out["wall_s"] = r.wall_s;
  py::list solutions;
  for (const auto& s : r.solutions) solutions.append(solutionDict(s));
  out["solutions"] = solutions;
  out["report"] = r.briefReport();
  return out;
}

py::dict synthesise(ModelPtr model, std::vector<double> t, std::vector<double> x, std::vector<double> y,
                    const std::string& method, std::optional<std::vector<std::string>> vars, const Bounds& bounds,
                    const std::map<std::string, double>& start, const std::string& network, const std::string& index,
                    double tol, const std::string& algorithm, int max_evals, uint64_t seed, int solutions,
                    double stop_rmse) {
  synth::TargetPoints target;
  target.timed = !t.empty();
  target.t = std::move(t), target.x = std::move(x), target.y = std::move(y);
  synth::SolverOptions o;
  o.algorithm = algorithm, o.max_evals = max_evals, o.seed = seed, o.solutions = solutions, o.stop_rmse = stop_rmse;
  std::string why;
  if (!o.isValid(&why)) throw py::value_error(why);
  if (!(tol > 0)) throw py::value_error("tol must be positive");
  const synth::DesignSpace d = designOf(*model, vars, bounds, start, o);
  std::optional<surrogate::SurrogateModel> net;
  std::optional<synth::PathIndex> paths;
  if (!network.empty()) net = surrogate::loadModel(network);
  if (!index.empty()) paths = synth::loadPathIndex(index);
  const synth::Method m = synth::parseMethod(method);
  synth::SynthesisResult r;
  std::optional<std::vector<double>> errors;
  {
    py::gil_scoped_release free;
    const synth::TrajectoryObjective f(*model, d, target, tol);
    r = synth::synthesise(f, m, o, net ? &*net : nullptr, paths ? &*paths : nullptr);
    if (!r.singular) errors = synth::standardErrors(f, r.design);
  }
  return resultDict(*model, d, r, errors);
}

}  // namespace

void bindSynth(py::module_& m) {
  m.def(
      "_read_target",
      [](ModelPtr model, const std::string& path) {
        const synth::TargetPoints t = synth::readTarget(path, &model->span());
        return py::make_tuple(t.t, t.x, t.y, t.point);
      },
      py::arg("model"), py::arg("path"), "A target CSV as synth --target reads it: (t, x, y, point); t empty: a path.");
  m.def("_synthesise", &synthesise, py::arg("model"), py::arg("t"), py::arg("x"), py::arg("y"), py::arg("method"),
        py::arg("vars"), py::arg("bounds"), py::arg("start"), py::arg("network"), py::arg("index"), py::arg("tol"),
        py::arg("algorithm"), py::arg("max_evals"), py::arg("seed"), py::arg("solutions"), py::arg("stop_rmse"),
        "The design `method` finds for the target (t empty: a path); mechsynth.synth is the way to call it.");
}

}  // namespace mechsynth::python
