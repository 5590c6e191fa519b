// mechsynth.Model: a linkage read from a file or a text, its parameters
// (nominal values, ranges, steps), outputs, units and span; and the errors a
// bad file or value raises, as Python exceptions that carry where.
#include <pybind11/stl.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "bindings.hpp"
#include "mechsynth/common/errors.hpp"
#include "mechsynth/multibody/format/linkage_format.hpp"

namespace mechsynth::python {

using multibody::Model;

namespace {

std::string number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.10g", v);
  return text;
}

// A missing or unreadable file is the OS's error, as open() raises it; a
// file that reads is parsed, its faults a LinkageError with file:line:col.
ModelPtr load(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    PyErr_SetObject(PyExc_FileNotFoundError,
                    py::make_tuple(2, "no linkage file '" + path + "'", path).ptr());
    throw py::error_already_set();
  }
  return std::make_shared<Model>(multibody::loadLinkage(path));
}

py::dict parameterDict(const multibody::Parameter& p) {
  py::dict d;
  d["name"] = p.name, d["nominal"] = p.nominal, d["lower"] = p.lower, d["upper"] = p.upper, d["step"] = p.step;
  return d;
}

std::vector<std::string> outputNames(const Model& m) {
  std::vector<std::string> names;
  for (const auto o : m.outputs()) names.push_back(m.points()[o.u()].name);
  return names;
}

void registerErrors(py::module_& m) {
  // LinkageError(ValueError): str() is "file:line:col: message"; .file, .line, .col say where.
  static py::exception<multibody::LinkageError> linkage(m, "LinkageError", PyExc_ValueError);
  static py::exception<common::FileError> file(m, "FileError", PyExc_OSError);
  static py::exception<common::NumericalFailure> numerical(m, "NumericalFailure", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr e) {
    try {
      if (e) std::rethrow_exception(e);
    } catch (const multibody::LinkageError& x) {
      py::object error = py::reinterpret_borrow<py::object>(linkage.ptr())(x.what());
      error.attr("file") = x.file;
      error.attr("line") = x.where.line;
      error.attr("col") = x.where.col;
      PyErr_SetObject(linkage.ptr(), error.ptr());
    } catch (const common::FileError& x) {
      file(x.what());
    } catch (const common::NumericalFailure& x) {
      numerical(x.what());
    }
  });
}

}  // namespace

std::string noSuch(const std::string& kind, const std::string& name, const std::vector<std::string>& known) {
  const std::string near = multibody::nearestName(name, known);
  return "no " + kind + " '" + name + "'" + (near.empty() ? "" : "; did you mean '" + near + "'?");
}

void checkParameters(const Model& model, const double* p, py::ssize_t n, py::ssize_t row, bool ranges) {
  const std::string where = row >= 0 ? " in row " + std::to_string(row) : "";
  if (n != model.np())
    throw py::value_error("expected " + std::to_string(model.np()) + " parameter values" + where + ", got " +
                          std::to_string(n));
  for (py::ssize_t k = 0; k < n; ++k) {
    const auto& par = model.parameters()[static_cast<size_t>(k)];
    if (!std::isfinite(p[k])) throw py::value_error("parameter '" + par.name + "'" + where + " is " + number(p[k]));
    // The range's own rounding: a value a relative 1e-12 outside still counts as in.
    const double slack = 1e-12 * std::max({std::abs(par.lower), std::abs(par.upper), 1.0});
    if (ranges && (p[k] < par.lower - slack || p[k] > par.upper + slack))
      throw py::value_error("parameter '" + par.name + "' = " + number(p[k]) + where + " is outside its range [" +
                            number(par.lower) + ", " + number(par.upper) + "]");
  }
}

void bindModel(py::module_& m) {
  registerErrors(m);
  py::class_<Model, std::shared_ptr<Model>>(m, "Model", "A planar linkage, as its linkage file describes it.")
      .def_static("load", &load, py::arg("path"), "Reads a linkage file (docs/linkage-format.md).")
      .def_static(
          "from_text",
          [](const std::string& text, const std::string& name) {
            return std::make_shared<Model>(multibody::parseLinkage(text, name));
          },
          py::arg("text"), py::arg("name") = "<text>", "Reads a linkage from its text; errors name `name`.")
      .def_property_readonly("parameters",
                             [](const Model& self) {
                               py::list l;
                               for (const auto& p : self.parameters()) l.append(parameterDict(p));
                               return l;
                             })
      .def_property_readonly("parameter_names", &Model::parameterNames)
      .def_property_readonly("nominal",
                             [](const Model& self) {
                               const auto v = self.nominal();
                               return py::array_t<double>(static_cast<py::ssize_t>(v.size()), v.data());
                             })
      .def_property_readonly("outputs", &outputNames, "The output points' names, in the results' order.")
      .def_property_readonly("length_unit", &Model::lengthUnit)
      .def_property_readonly("angle_unit", &Model::angleUnit)
      .def_property_readonly("analysis",
                             [](const Model& self) {
                               return self.analysis() == multibody::Analysis::Kinematic ? "kinematic" : "dynamic";
                             })
      .def_property_readonly("dof", &Model::dof)
      .def_property_readonly("span",
                             [](const Model& self) {
                               return py::make_tuple(self.span().t0, self.span().t1, self.span().samples);
                             })
      .def(
          "output_index",
          [](const Model& self, const std::string& name) {
            const auto column = self.outputColumn(name);
            if (!column) throw py::key_error(noSuch("output point", name, outputNames(self)));
            return *column / 2;
          },
          py::arg("name"), "The index of the output point `name` in a result's points.")
      .def(
          "to_text",
          [](const Model& self, std::optional<std::vector<double>> p) {
            if (!p) return multibody::writeLinkage(self);
            checkParameters(self, p->data(), static_cast<py::ssize_t>(p->size()));
            return multibody::writeLinkage(self, *p);
          },
          py::arg("p") = py::none(), "The model as linkage text, with the parameters' nominal values p.")
      .def("__repr__", [](const Model& self) {
        return "<mechsynth.Model: " + std::to_string(self.bodies().size() - 1) + " moving bodies, " +
               std::to_string(self.np()) + " parameters, " + std::to_string(self.outputs().size()) + " outputs>";
      });
}

}  // namespace mechsynth::python
