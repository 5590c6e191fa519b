// The linkage text format: reading a file into a Model and writing a Model
// back as text. The format is documented in docs/linkage-format.md.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "mechsynth/multibody/format/linkage_lexer.hpp"
#include "mechsynth/multibody/model/model.hpp"

namespace mechsynth::multibody {

/// Parses a linkage description; throws LinkageError ("file:line:col: message").
Model parseLinkage(std::string_view text, const std::string& file = "<text>");
/// Reads and parses a file; an unreadable file is a LinkageError at 0:0.
Model loadLinkage(const std::string& path);

/// The model as linkage text, with parameter nominal values `p` (default: the
/// model's own); reading it back gives the same model.
std::string writeLinkage(const Model& model, std::span<const double> p = {});

/// The linkage text `text` (read from `file`, a model of `model`) with each
/// parameter's nominal value replaced by p's, and nothing else changed: the
/// user's expressions, comments and layout stay. nullopt when the result
/// would not read back as `model` at p (then writeLinkage is the way).
std::optional<std::string> rewriteParameterValues(std::string_view text, const std::string& file, const Model& model,
                                                  std::span<const double> p);

/// The closest of `candidates` to `name` (edit distance), or "" if none is close.
std::string nearestName(const std::string& name, const std::vector<std::string>& candidates);

}  // namespace mechsynth::multibody
