// The paper's evaluation protocol from Python: every method on the same
// seeded random cases (synth::runComparison, on C++ threads with the GIL
// released), each case's results and each method's statistics as Python
// objects (mechsynth.compare in synth.py builds the methods and the table).
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <deque>

#include "bindings.hpp"
#include "mechsynth/surrogate/model_file.hpp"
#include "mechsynth/synth/comparison/comparison.hpp"

namespace mechsynth::python {

namespace {

py::dict statsDict(const synth::MethodStats& s) {
  py::dict d;
  d["label"] = s.label, d["rmse_median"] = s.rmse_median, d["rmse_p90"] = s.rmse_p90, d["rmse_max"] = s.rmse_max;
  d["under_0.01"] = s.under_001, d["under_1"] = s.under_1, d["singular"] = s.singular;
  d["under_relative"] = s.under_relative, d["param_error_median"] = s.param_error_median;
  d["calls_median"] = s.calls_median, d["ms_median"] = s.ms_median, d["ms_mean"] = s.ms_mean;
  d["chamfer_median"] = s.chamfer_median, d["exact_found_median"] = s.exact_found_median;
  return d;
}

py::dict caseDict(const multibody::Model& m, const synth::CaseResult& c, const std::vector<std::string>& labels) {
  py::dict d, results;
  d["truth"] = c.truth, d["target"] = c.target, d["size"] = c.size;
  for (size_t k = 0; k < c.result.size(); ++k) {
    const auto& r = c.result[k];
    py::dict one, parameters;
    for (size_t j = 0; j < r.parameters.size(); ++j) parameters[py::str(m.parameters()[j].name)] = r.parameters[j];
    one["parameters"] = parameters, one["rmse"] = r.rmse, one["singular"] = r.singular;
    one["simulator_calls"] = r.simulator_calls, one["wall_s"] = r.wall_s, one["termination"] = r.termination;
    results[py::str(labels[k])] = one;
  }
  d["results"] = results;
  return d;
}

// methods: (label, method name, network file or "") each.
py::dict compare(ModelPtr model, const std::vector<std::tuple<std::string, std::string, std::string>>& methods,
                 int cases, uint64_t seed, int threads, double noise, bool noise_relative, int free_points,
                 int max_evals) {
  synth::ComparisonOptions o;
  o.cases = cases, o.seed = seed, o.threads = threads, o.noise = noise, o.noise_relative = noise_relative;
  o.free_points = free_points, o.progress = false, o.solver.max_evals = max_evals;
  std::string why;
  if (!o.isValid(&why)) throw py::value_error(why);
  if (methods.empty()) throw py::value_error("compare needs at least one method");
  std::deque<surrogate::SurrogateModel> networks;  // stable addresses for the methods' pointers
  std::vector<synth::ComparedMethod> compared;
  std::vector<std::string> labels;
  for (const auto& [label, method, network] : methods) {
    synth::ComparedMethod c{label, synth::parseMethod(method)};
    if (!network.empty()) c.network = &networks.emplace_back(surrogate::loadModel(network));
    if ((c.method == synth::Method::Surrogate || c.method == synth::Method::Hybrid) && !c.network)
      throw py::value_error("method '" + label + "' needs a network");
    compared.push_back(c), labels.push_back(label);
  }
  std::vector<synth::CaseResult> results;
  std::vector<synth::MethodStats> stats;
  {
    py::gil_scoped_release free;
    results = synth::runComparison(*model, compared, o);
    for (size_t k = 0; k < compared.size(); ++k) stats.push_back(synth::summarise(results, k, labels[k]));
  }
  py::dict out;
  py::list case_list, stat_list;
  for (const auto& c : results) case_list.append(caseDict(*model, c, labels));
  for (const auto& s : stats) stat_list.append(statsDict(s));
  out["cases"] = case_list, out["stats"] = stat_list;
  return out;
}

}  // namespace

void bindCompare(py::module_& m) {
  m.def("_compare", &compare, py::arg("model"), py::arg("methods"), py::arg("cases"), py::arg("seed"),
        py::arg("threads"), py::arg("noise"), py::arg("noise_relative"), py::arg("free_points"), py::arg("max_evals"),
        "Every method on the same random cases; mechsynth.compare is the way to call it.");
}

}  // namespace mechsynth::python
