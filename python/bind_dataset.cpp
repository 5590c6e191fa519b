// The dataset folders' check, the C++ reader's own (sizes, shapes, counts,
// finite values and, in full, every file's XXH3 checksum), so that Python
// opens a folder exactly when `mechsynth train` would; mechsynth.dataset maps
// the checked files with numpy.
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "mechsynth/synth/dataset/dataset.hpp"

namespace mechsynth::python {

void bindDataset(py::module_& m) {
  m.def(
      "_check_dataset",
      [](const std::vector<std::string>& folders, bool full) {
        py::gil_scoped_release free;  // a full check reads every byte
        const synth::DatasetReader reader(folders, full ? synth::DatasetCheck::Full : synth::DatasetCheck::Header);
        return reader.size();
      },
      py::arg("folders"), py::arg("full") = true,
      "Checks dataset folders as one (ValueError naming the folder, file and fault); their set count.");
}

}  // namespace mechsynth::python
