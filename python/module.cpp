// mechsynth._mechsynth: the C++ engine for Python (the package mechsynth
// re-exports it beside its pure-Python parts, mechsynth.torch among them).
#include "bindings.hpp"

PYBIND11_MODULE(_mechsynth, m) {
  m.doc() = "mechsynth's planar multibody engine: linkage files, IDAS runs and their exact sensitivities";
  mechsynth::python::bindModel(m);
  mechsynth::python::bindSimulation(m);
  mechsynth::python::bindBatch(m);
  mechsynth::python::bindDataset(m);
  mechsynth::python::bindSynth(m);
  mechsynth::python::bindCompare(m);
  m.attr("sundials_version") = mechsynth::multibody::sundialsVersion();
}
