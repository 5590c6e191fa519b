// What `mechsynth compare` draws (compare_pictures.cpp): the RMSE
// distribution, the first cases' overlays (and pages), and one case's
// several exact solutions.
#pragma once

#include <string>
#include <vector>

#include "apps/compare.hpp"
#include "mechsynth/synth/comparison/comparison.hpp"

namespace mechsynth::apps {

/// v with `digits` significant digits, as the report writes numbers.
std::string formatted(double v, int digits = 3);

/// Each method's log10 RMSE over the cases, sorted: the whole distribution at a glance (SVG).
std::string distribution(const std::vector<synth::CaseResult>& cases, const std::vector<std::string>& labels,
                         const std::string& unit);

/// The first job.overlays cases as case_N.svg in job.out (true and
/// estimated trajectories; the paper's figures 9 and 10), with job.view each
/// as case_N.html too; the SVGs' file names.
std::vector<std::string> writeOverlays(const CompareJob& job, const multibody::Model& model,
                                       const synth::ComparisonOptions& opt,
                                       const std::vector<synth::ComparedMethod>& methods, size_t shown,
                                       const std::vector<synth::CaseResult>& cases);

/// The first case where a method found two or more distinct exact
/// mechanisms: each moving through the points, its cognates dashed
/// (solutions_case_N.svg; with `view` also solutions_case_N.html, side by
/// side). The files' name without its extension; empty when none did.
std::string drawSolutions(const multibody::Model& model, const std::vector<synth::ComparedMethod>& methods,
                          const std::vector<synth::CaseResult>& cases, const std::string& out, bool view);

}  // namespace mechsynth::apps
