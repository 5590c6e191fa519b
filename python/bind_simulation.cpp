// One run: mechsynth.Simulator (options fixed, reused run after run, as the
// C++ one is) and Model.simulate; the Result's arrays are views of the C++
// result, and its typed Stop says how the run ended.
#include <pybind11/stl.h>

#include <chrono>

#include "bindings.hpp"

namespace mechsynth::python {

using multibody::Model;
using multibody::SimulationResult;
using multibody::Simulator;
using Vector = py::array_t<double, py::array::c_style | py::array::forcecast>;

multibody::SimulatorOptions RunOptions::simulatorOptions(const Model& model) const {
  auto o = multibody::SimulatorOptions::outputsOnly();
  o.sensitivities = sensitivities;
  o.rtol = rtol, o.atol = atol;
  o.sens_parameters = parameters;
  for (const auto& name : parameters)
    if (!model.findParameter(name)) throw py::value_error(noSuch("parameter", name, model.parameterNames()));
  return o;
}

namespace {

/// A run's result and the model it came from (for the names).
struct Result {
  std::shared_ptr<SimulationResult> run;
  ModelPtr model;

  py::ssize_t T() const { return run->t.size(); }
  py::ssize_t K() const { return static_cast<py::ssize_t>(model->outputs().size()); }
  py::ssize_t P() const { return static_cast<py::ssize_t>(run->dpoints.size()); }
};

/// A Simulator with its model, so that the model outlives it.
struct BoundSimulator {
  ModelPtr model;
  std::unique_ptr<Simulator> simulator;

  bool check_ranges = true;

  BoundSimulator(ModelPtr m, const RunOptions& o, std::optional<std::vector<double>> times)
      : model(std::move(m)), check_ranges(o.check_ranges) {
    auto options = o.simulatorOptions(*model);
    if (times) options.times = std::move(*times);
    simulator = std::make_unique<Simulator>(*model, std::move(options));
  }

  Result run(const Vector& p) {
    if (p.ndim() != 1)
      throw py::value_error("p must be one vector of " + std::to_string(model->np()) + " values, got " +
                            std::to_string(p.ndim()) + " dimensions");
    checkParameters(*model, p.data(), p.size(), -1, check_ranges);
    auto r = std::make_shared<SimulationResult>();
    {
      py::gil_scoped_release free;
      simulator->run(std::span<const double>(p.data(), static_cast<size_t>(p.size())), *r);
    }
    return {std::move(r), model};
  }

  /// The same runs timed in C++ alone (Simulator::run into a new result, as
  /// a C++ caller writes it): each run's seconds, the binding's benchmark's
  /// baseline.
  py::array_t<double> cppSeconds(const Vector& p, int runs) {
    checkParameters(*model, p.data(), p.size(), -1, check_ranges);
    py::array_t<double> seconds(runs);
    double* out = seconds.mutable_data();
    py::gil_scoped_release free;
    for (int k = 0; k < runs; ++k) {
      const auto start = std::chrono::steady_clock::now();
      const SimulationResult r = simulator->run(std::span<const double>(p.data(), static_cast<size_t>(p.size())));
      out[k] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    }
    return seconds;
  }
};

}  // namespace

RunOptions runOptions(bool sensitivities, double rtol, double atol, std::optional<std::vector<std::string>> names,
                      bool check_ranges) {
  if (!(rtol >= 0.0) || !(atol >= 0.0)) throw py::value_error("rtol and atol must be >= 0 (0: the model's default)");
  return {sensitivities, rtol, atol, names.value_or(std::vector<std::string>{}), check_ranges};
}

namespace {

void bindStop(py::module_& m) {
  py::enum_<multibody::Termination>(m, "StopKind", "How a run ended.")
      .value("completed", multibody::Termination::Success)
      .value("singular", multibody::Termination::Singular)
      .value("failed", multibody::Termination::Failure);
  py::enum_<multibody::StopReason>(m, "StopReason", "Why a run ended before its span's end.")
      .value("none", multibody::StopReason::None)
      .value("non_finite_parameter", multibody::StopReason::NonFiniteParameter)
      .value("degenerate_geometry", multibody::StopReason::DegenerateGeometry)
      .value("singular_at_start", multibody::StopReason::SingularAtStart)
      .value("singular_configuration", multibody::StopReason::SingularConfiguration)
      .value("integrator_failure", multibody::StopReason::IntegratorFailure)
      .value("stopped_early", multibody::StopReason::StoppedEarly);
  py::class_<multibody::SimulationSummary>(m, "Stop", "How and where a run ended, and its cost.")
      .def_property_readonly("kind", &multibody::SimulationSummary::termination)
      .def_readonly("reason", &multibody::SimulationSummary::reason)
      .def_readonly("time", &multibody::SimulationSummary::t_end, "the last instant reached [s]")
      .def_readonly("cause", &multibody::SimulationSummary::cause, "empty when completed")
      .def_readonly("steps", &multibody::SimulationSummary::steps)
      .def_readonly("wall_s", &multibody::SimulationSummary::wall_s)
      .def_property_readonly("ok", &multibody::SimulationSummary::ok)
      .def("__bool__", &multibody::SimulationSummary::ok)
      .def("__repr__", &multibody::SimulationSummary::briefReport);
}

void bindResult(py::module_& m) {
  py::class_<Result>(m, "Result", "One run: instants, output points and their sensitivities, as numpy views.")
      .def_property_readonly("t", [](const Result& r) { return viewOf(r.run, r.run->t.data(), {r.T()}, {1}); })
      .def_property_readonly(
          "points",
          [](const Result& r) { return viewOf(r.run, r.run->points.data(), {r.T(), r.K(), 2}, {1, 2 * r.T(), r.T()}); },
          "(T, K, 2): output point k's x and y at instant t [length]")
      .def_property_readonly(
          "jacobian",
          [](const Result& r) -> py::object {
            if (r.P() == 0) return py::none();
            return viewOf(r.run, r.run->dpoints.all().data(), {r.T(), r.K(), 2, r.P()},
                          {1, 2 * r.T(), r.T(), 2 * r.K() * r.T()});
          },
          "(T, K, 2, P): d points / d parameters (None without sensitivities)")
      .def_property_readonly("parameters",
                             [](const Result& r) {
                               std::vector<std::string> names;
                               for (const int k : r.run->sens) names.push_back(r.model->parameters()[k].name);
                               return names;
                             })
      .def_property_readonly("stop", [](const Result& r) { return r.run->summary; })
      .def_property_readonly("ok", [](const Result& r) { return r.run->summary.ok(); });
}

}  // namespace

void bindSimulation(py::module_& m) {
  bindStop(m);
  bindResult(m);
  const char* doc = "Runs the model at p (default: its nominal values).";
  py::class_<BoundSimulator>(m, "Simulator", "Runs one model with fixed options, run after run.")
      .def(py::init([](ModelPtr model, bool sensitivities, double rtol, double atol,
                       std::optional<std::vector<std::string>> parameters, std::optional<std::vector<double>> times,
                       bool check_ranges) {
             return std::make_unique<BoundSimulator>(
                 std::move(model), runOptions(sensitivities, rtol, atol, std::move(parameters), check_ranges),
                 std::move(times));
           }),
           py::arg("model"), py::kw_only(), py::arg("sensitivities") = false, py::arg("rtol") = 0.0,
           py::arg("atol") = 0.0, py::arg("parameters") = py::none(), py::arg("times") = py::none(),
           py::arg("check_ranges") = true)
      .def("run", &BoundSimulator::run, py::arg("p"), doc)
      .def("_cpp_seconds", &BoundSimulator::cppSeconds, py::arg("p"), py::arg("runs"),
           "each of `runs` runs at p timed in C++ alone [s] (the benchmark's baseline)");
  py::object model_class = m.attr("Model");
  model_class.attr("simulate") = py::cpp_function(
      [](ModelPtr model, std::optional<Vector> p,
         bool sensitivities, double rtol, double atol, std::optional<std::vector<std::string>> parameters,
         std::optional<std::vector<double>> times, bool check_ranges) {
        const auto nominal = model->nominal();
        BoundSimulator s(model, runOptions(sensitivities, rtol, atol, std::move(parameters), check_ranges),
                         std::move(times));
        return s.run(p ? *p : Vector(static_cast<py::ssize_t>(nominal.size()), nominal.data()));
      },
      py::name("simulate"), py::is_method(model_class), py::arg("p") = py::none(),
      py::kw_only(), py::arg("sensitivities") = false, py::arg("rtol") = 0.0, py::arg("atol") = 0.0,
      py::arg("parameters") = py::none(), py::arg("times") = py::none(), py::arg("check_ranges") = true, doc);
}

}  // namespace mechsynth::python
