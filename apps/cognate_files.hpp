// A four-bar's cognates written as linkage files, each checked by simulating it.
#pragma once

#include <ostream>
#include <span>
#include <string>

#include "mechsynth/multibody/model/model.hpp"

namespace mechsynth::apps {

/// Writes DIR/cognate_left.linkage and DIR/cognate_right.linkage (atomically)
/// for the model at parameters p, and says on `out` what each is and how
/// closely its simulated trajectory follows the original's. A model without
/// cognates exits 2 (ExitError) saying why.
void writeCognateFiles(const multibody::Model& m, std::span<const double> p, const std::string& dir, std::ostream& out);

}  // namespace mechsynth::apps
