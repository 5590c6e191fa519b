// Model.simulate_batch: N parameter sets run on C++ threads with the GIL
// released (common::runJob, as the dataset shares its sets), each thread
// with its own Simulator, each set writing its own rows of one numpy array,
// so the result does not depend on the schedule. A set that stops early
// keeps the instants it reached; the rest of its rows are NaN.
#include <pybind11/stl.h>

#include <atomic>
#include <cstring>
#include <limits>

#include "bindings.hpp"
#include "mechsynth/common/job_runner.hpp"

namespace mechsynth::python {

using multibody::Model;
using multibody::SimulationResult;
using multibody::Simulator;

namespace {

struct BatchResult {
  py::array_t<double> t;         ///< (T) the instants every set is asked for [s]
  py::array_t<double> points;    ///< (N, T, K, 2)
  py::object jacobian;           ///< (N, T, K, 2, P), or None
  py::array_t<bool> ok;          ///< (N) completed
  py::array_t<int> termination;  ///< (N) a StopKind's value
  py::array_t<double> t_end;     ///< (N) the last instant reached [s]
  std::vector<std::string> causes;      ///< (N) empty where completed
  std::vector<std::string> parameters;  ///< the jacobian's last axis
};

// Set n's rows of the batch, from its run (r's columns are outputs x, y).
void copyRun(const SimulationResult& r, py::ssize_t n, py::ssize_t T, double* points, double* jacobian) {
  const py::ssize_t C = r.points.cols(), P = static_cast<py::ssize_t>(r.dpoints.size());
  const py::ssize_t reached = std::min<py::ssize_t>(r.points.rows(), T);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  double* out = points + n * T * C;
  for (py::ssize_t t = 0; t < T; ++t)
    for (py::ssize_t c = 0; c < C; ++c) out[t * C + c] = t < reached ? r.points(t, c) : nan;
  if (!jacobian) return;
  double* J = jacobian + n * T * C * P;
  for (py::ssize_t k = 0; k < P; ++k) {
    const auto d = r.dpoints[static_cast<size_t>(k)];
    for (py::ssize_t t = 0; t < T; ++t)
      for (py::ssize_t c = 0; c < C; ++c) J[(t * C + c) * P + k] = t < reached ? d(t, c) : nan;
  }
}

BatchResult simulateBatch(ModelPtr model, const py::array_t<double, py::array::c_style | py::array::forcecast>& P,
                          int threads, bool sensitivities, double rtol, double atol,
                          std::optional<std::vector<std::string>> names, std::optional<std::vector<double>> times,
                          bool check_ranges) {
  if (P.ndim() != 2)
    throw py::value_error("P must be an N x " + std::to_string(model->np()) + " array, got " +
                          std::to_string(P.ndim()) + " dimensions");
  if (threads < 1) throw py::value_error("threads must be at least 1");
  const py::ssize_t N = P.shape(0), np = P.shape(1);
  for (py::ssize_t n = 0; n < N; ++n) checkParameters(*model, P.data(n, 0), np, n, check_ranges);
  auto options = runOptions(sensitivities, rtol, atol, std::move(names), check_ranges).simulatorOptions(*model);
  if (times) options.times = *times;
  std::string why;
  if (!options.isValid(&why)) throw py::value_error(why);

  // The instants from the first thread's simulator, built here (a bad option
  // raises before the GIL is let go); the other threads build their own.
  const auto first = std::make_shared<Simulator>(*model, options);
  const std::vector<double>& instants = first->outputTimes();
  const auto T = static_cast<py::ssize_t>(instants.size());
  const auto K = static_cast<py::ssize_t>(model->outputs().size());
  BatchResult b;
  for (const auto& name : options.sens_parameters) b.parameters.push_back(name);
  if (sensitivities && b.parameters.empty()) b.parameters = model->parameterNames();
  const auto S = static_cast<py::ssize_t>(b.parameters.size());
  b.t = py::array_t<double>(T, instants.data());
  b.points = py::array_t<double>({N, T, K, py::ssize_t(2)});
  py::array_t<double> jacobian;
  if (sensitivities) jacobian = py::array_t<double>({N, T, K, py::ssize_t(2), S});
  b.ok = py::array_t<bool>(N);
  b.termination = py::array_t<int>(N);
  b.t_end = py::array_t<double>(N);
  b.causes.resize(static_cast<size_t>(N));

  double* points = b.points.mutable_data();
  double* J = sensitivities ? jacobian.mutable_data() : nullptr;
  bool* ok = b.ok.mutable_data();
  int* termination = b.termination.mutable_data();
  double* t_end = b.t_end.mutable_data();
  const double* p = P.data();
  {
    py::gil_scoped_release free;
    std::atomic<bool> first_taken{false};
    common::runJob(N, {nullptr, threads, nullptr}, [&] {
      auto sim = first_taken.exchange(true) ? std::make_shared<Simulator>(*model, options) : first;
      return [&, sim, r = std::make_shared<SimulationResult>()](int64_t n) {
        sim->run(std::span<const double>(p + n * np, static_cast<size_t>(np)), *r);
        copyRun(*r, n, T, points, J);
        ok[n] = r->summary.ok();
        termination[n] = static_cast<int>(r->summary.termination());
        t_end[n] = r->summary.t_end;
        b.causes[static_cast<size_t>(n)] = r->summary.cause;
      };
    });
  }
  b.jacobian = sensitivities ? py::object(jacobian) : py::none();
  return b;
}

}  // namespace

void bindBatch(py::module_& m) {
  py::class_<BatchResult>(m, "BatchResult", "N runs: points (N, T, K, 2), NaN past where a set stopped.")
      .def_readonly("t", &BatchResult::t)
      .def_readonly("points", &BatchResult::points)
      .def_readonly("jacobian", &BatchResult::jacobian, "(N, T, K, 2, P), or None without sensitivities")
      .def_readonly("ok", &BatchResult::ok, "(N) whether each set completed")
      .def_readonly("termination", &BatchResult::termination, "(N) each set's StopKind value")
      .def_readonly("t_end", &BatchResult::t_end, "(N) the last instant each set reached [s]")
      .def_readonly("causes", &BatchResult::causes, "(N) why each set stopped (empty where completed)")
      .def_readonly("parameters", &BatchResult::parameters);
  py::object model_class = m.attr("Model");
  model_class.attr("simulate_batch") = py::cpp_function(
      &simulateBatch, py::name("simulate_batch"), py::is_method(model_class), py::arg("P"), py::kw_only(),
      py::arg("threads") = 1, py::arg("sensitivities") = false, py::arg("rtol") = 0.0, py::arg("atol") = 0.0,
      py::arg("parameters") = py::none(), py::arg("times") = py::none(), py::arg("check_ranges") = true,
      "Runs the model at each row of P (N x np) on `threads` C++ threads, the GIL released.");
}

}  // namespace mechsynth::python
