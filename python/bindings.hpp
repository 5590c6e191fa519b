// The Python module's parts, each bound in its own file: the model and its
// errors (bind_model.cpp), one run (bind_simulation.cpp), a batch of runs on
// C++ threads (bind_batch.cpp), the dataset folders' check (bind_dataset.cpp),
// synthesis (bind_synth.cpp) and the comparison of methods (bind_compare.cpp). Arrays go to numpy as views of the C++
// results' memory, each holding its result alive (a capsule as its base),
// so they outlive the Python objects they came from.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mechsynth/multibody/integrator/simulator.hpp"
#include "mechsynth/multibody/model/model.hpp"

namespace mechsynth::python {

namespace py = pybind11;
using ModelPtr = std::shared_ptr<multibody::Model>;  // pybind11 holds no pointer to const

void bindModel(py::module_& m);
void bindSimulation(py::module_& m);
void bindBatch(py::module_& m);
void bindDataset(py::module_& m);
void bindSynth(py::module_& m);
void bindCompare(py::module_& m);

/// The run options a Python call names (rtol, atol 0: the model's defaults).
struct RunOptions {
  bool sensitivities = false;
  double rtol = 0.0, atol = 0.0;
  std::vector<std::string> parameters;  ///< the sensitivities' parameters; empty: all
  bool check_ranges = true;             ///< refuse values outside their parameters' ranges
  multibody::SimulatorOptions simulatorOptions(const multibody::Model& model) const;
};

/// "no KIND 'name'", with "; did you mean 'X'?" where one of `known` is near it.
std::string noSuch(const std::string& kind, const std::string& name, const std::vector<std::string>& known);

/// The options of a call, checked (a ValueError for negative tolerances).
RunOptions runOptions(bool sensitivities, double rtol, double atol, std::optional<std::vector<std::string>> names,
                      bool check_ranges);

/// The parameter vector p (np values, finite, each within its range unless
/// !ranges), or a ValueError naming what is wrong; `row` >= 0 names the row
/// of a batch.
void checkParameters(const multibody::Model& model, const double* p, py::ssize_t n, py::ssize_t row = -1,
                     bool ranges = true);

/// A numpy array over `data` with the given shape and strides [elements],
/// keeping `owner` alive for as long as the array (or a view of it) lives.
template <class T>
py::array_t<double> viewOf(std::shared_ptr<T> owner, const double* data, std::vector<py::ssize_t> shape,
                           std::vector<py::ssize_t> strides) {
  for (auto& s : strides) s *= static_cast<py::ssize_t>(sizeof(double));
  auto* keep = new std::shared_ptr<T>(std::move(owner));
  py::capsule base(keep, [](void* p) { delete static_cast<std::shared_ptr<T>*>(p); });
  return py::array_t<double>(std::move(shape), std::move(strides), data, base);
}

}  // namespace mechsynth::python
