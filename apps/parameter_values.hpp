// The model's parameters with a command's --set NAME=VALUE overrides.
#pragma once

#include <string>
#include <vector>

#include "mechsynth/multibody/model/model.hpp"

namespace mechsynth::apps {

/// The whole of `text` as a finite number; otherwise exit 2 (ExitError) as "WHAT: 'text' is not a number".
double parseNumber(const std::string& text, const std::string& what);

/// The index of the parameter `name`; otherwise exit 2 as "WHAT: the model
/// has no parameter 'name'; did you mean 'nearest'?".
int parameterIndex(const multibody::Model& m, const std::string& name, const std::string& what);

/// The nominal parameters with each NAME=VALUE applied; bad input exits 2
/// (ExitError) naming the option, with the nearest parameter's name.
std::vector<double> parameterValues(const multibody::Model& m, const std::vector<std::string>& sets);

}  // namespace mechsynth::apps
