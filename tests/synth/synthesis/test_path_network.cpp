// The timing-free surrogate's training set (path_network.hpp) for models
// with different placements: the nine-variable four-bar (moved, turned and
// scaled: its six lengths as proportions of their total), the paper's four-bar
// (its pivot fixed: six outputs in their ranges, one frame per view) and the
// offset slider-crank; the set does not depend on the thread count; a
// network's estimates come back in the design's order, inside the box.
#include <doctest/doctest.h>

#include <cmath>
#include <cstring>

#include "mechsynth/multibody/format/linkage_format.hpp"
#include "mechsynth/surrogate/trainer.hpp"
#include "mechsynth/synth/synthesis/path_network.hpp"

using namespace mechsynth;

namespace {

const std::string kExamples = std::string(MECHSYNTH_SOURCE_DIR) + "/examples/";

bool sameData(const surrogate::TrainingData& a, const surrogate::TrainingData& b) {
  if (a.size() != b.size()) return false;
  for (int64_t i = 0; i < a.size(); ++i)
    if (std::memcmp(a.trajectory(i), b.trajectory(i), static_cast<size_t>(a.trajectoryFloats()) * sizeof(float)) != 0)
      return false;
  return true;
}

}  // namespace

TEST_CASE("path training set: the nine-variable four-bar's proportions, the same with 1 or 2 threads") {
  const multibody::Model m = multibody::loadLinkage(kExamples + "classical/fourbar9.linkage");
  synth::PathTrainingOptions o;
  o.designs = 150, o.views = 2, o.seed = 3, o.progress = false, o.threads = 1;
  const synth::PathTrainingSet one = synth::makePathTrainingSet(m, o);
  o.threads = 2;
  const synth::PathTrainingSet two = synth::makePathTrainingSet(m, o);
  CHECK(sameData(one.data, two.data));
  const auto& net = one.network;
  REQUIRE(net.path.has_value());
  CHECK((net.path->shift && net.path->rotate && net.path->scale));
  CHECK(net.names == std::vector<std::string>{"r1", "r2", "r3", "r4", "rcx", "rcy"});
  CHECK(net.path->sized == std::vector<bool>(6, true));
  CHECK(net.arch.steps == 64);
  CHECK(one.data.size() == 150 * 2 * 2);  // two frames per view
  for (size_t j = 0; j < 6; ++j) CHECK(net.lower[j] < net.upper[j]);
  CHECK(net.lower[0] > -0.02);  // r1: a share of the total, never negative
  CHECK(net.upper[0] < 1.02);
  // the shares' magnitudes add up to one; their total is some times the path's size
  for (int64_t i = 0; i < one.data.size(); i += 13) {
    double total = 0;
    for (int j = 0; j < 6; ++j) total += std::abs(one.data.params(i)[j]);
    CHECK(total == doctest::Approx(1.0).epsilon(1e-12));
  }
  CHECK(net.path->scale_per_size > 0.5);
  // every descriptor is centred and of unit RMS size
  for (int64_t i = 0; i < one.data.size(); i += 37) {
    const float* d = one.data.trajectory(i);
    double mx = 0, my = 0, r2 = 0;
    for (int k = 0; k < 64; ++k) mx += d[2 * k] / 64.0, my += d[2 * k + 1] / 64.0;
    for (int k = 0; k < 64; ++k) r2 += (d[2 * k] * d[2 * k] + d[2 * k + 1] * d[2 * k + 1]) / 64.0;
    CHECK(std::abs(mx) < 1e-5);
    CHECK(std::abs(my) < 1e-5);
    CHECK(std::sqrt(r2) == doctest::Approx(1.0).epsilon(1e-5));
  }
}

TEST_CASE("path training set: the paper's four-bar and the offset slider-crank, pivots fixed: no placement, outputs in their ranges") {
  for (const char* file : {"fourbar_paper.linkage", "slider_crank_offset.linkage"}) {
    INFO(file);
    const multibody::Model m = multibody::loadLinkage(kExamples + file);
    synth::PathTrainingOptions o;
    o.designs = 60, o.views = 3, o.progress = false;
    synth::PathTrainingSet set = synth::makePathTrainingSet(m, o);
    auto& net = set.network;
    REQUIRE(net.path.has_value());
    CHECK(!net.path->shift);
    CHECK(static_cast<int>(net.names.size()) == m.np());
    CHECK(set.data.size() == 60 * 3);  // one frame per view
    for (size_t j = 0; j < net.names.size(); ++j) {
      CHECK(!net.path->sized[j]);
      CHECK(net.lower[j] == m.parameters()[j].lower);
      CHECK(net.upper[j] == m.parameters()[j].upper);
    }
    // an untrained network's estimates: one per frame, in the design's order, inside the box
    net.input_offset = {0, 0}, net.input_scale = {1, 1};  // untrained: the estimates' form, not their values
    std::vector<int> index;
    std::vector<double> lower, upper;
    for (int k = m.np(); k-- > 0;)  // reversed: the estimate must follow the design's order, not the network's
      index.push_back(k), lower.push_back(m.parameters()[static_cast<size_t>(k)].lower),
          upper.push_back(m.parameters()[static_cast<size_t>(k)].upper);
    const std::vector<double> x{0, 10, 10, 0, -5}, y{0, 0, 10, 10, 5};
    const synth::PathEstimates e = synth::pathEstimates(net, m, index, lower, upper, x, y);
    REQUIRE(e.designs.size() == 1);
    for (size_t k = 0; k < index.size(); ++k) {
      CHECK(e.designs[0][k] >= lower[k]);
      CHECK(e.designs[0][k] <= upper[k]);
      CHECK(e.spread[k] == doctest::Approx(upper[k] - lower[k]));
    }
  }
}
