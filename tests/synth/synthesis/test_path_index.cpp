// The nearest-neighbour inverse of a path (path_index.hpp): it files the
// designs a path network of the same seed trains on, the same with 1 or 2
// threads; a design's own curve, moved, turned and scaled, retrieves that
// design scaled to it (the descriptor's invariance, checked against the
// similarity applied); the file round-trips and a cut, foreign or other
// model's file is a clear error; the hybrid from the index solves exact paths.
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "mechsynth/multibody/format/linkage_format.hpp"
#include "mechsynth/multibody/integrator/simulator.hpp"
#include "mechsynth/synth/synthesis/path_index.hpp"
#include "mechsynth/synth/synthesis/synthesis.hpp"

using namespace mechsynth;

namespace {

const std::string kExamples = std::string(MECHSYNTH_SOURCE_DIR) + "/examples/";

synth::PathTrainingOptions smallSet(uint64_t seed, int designs) {
  synth::PathTrainingOptions o;
  o.designs = designs, o.seed = seed, o.progress = false, o.threads = 1;
  return o;
}

// The nine-variable four-bar's parameters: r1 r2 r3 r4 rcx rcy th0 x0 y0.
std::vector<double> moved(std::vector<double> p, double scale, double turn, double dx, double dy) {
  for (int k = 0; k < 6; ++k) p[static_cast<size_t>(k)] *= scale;
  p[6] = std::fmod(p[6] + turn, 2.0 * M_PI);
  p[7] += dx, p[8] += dy;
  return p;
}

}  // namespace

TEST_CASE("path index: the training set's designs, the same with 1 or 2 threads, each shape in units of its cycle") {
  const multibody::Model m = multibody::loadLinkage(kExamples + "classical/fourbar9.linkage");
  synth::PathTrainingOptions o = smallSet(4, 120);
  const synth::PathIndex one = synth::buildPathIndex(m, o);
  o.threads = 2;
  const synth::PathIndex two = synth::buildPathIndex(m, o);
  CHECK(one.descriptors == two.descriptors);
  CHECK(one.shapes == two.shapes);
  CHECK(one.names == std::vector<std::string>{"r1", "r2", "r3", "r4", "rcx", "rcy"});
  CHECK(one.entries() == 120);  // one frame per design
  const synth::PathDesigns drawn = synth::drawPathDesigns(m, smallSet(4, 120), false);
  REQUIRE(drawn.designs.size() == 120);
  for (size_t e = 0; e < one.entries(); e += 7) {
    const auto& p = drawn.designs[static_cast<size_t>(one.design[e])].params;
    // r1 / r2 is the design's, whatever the cycle's size
    CHECK(one.shapes[6 * e] / one.shapes[6 * e + 1] == doctest::Approx(p[0] / p[1]).epsilon(1e-12));
  }
}

TEST_CASE("path index: a design's curve moved, turned and scaled retrieves that design, scaled (12 designs)") {
  const multibody::Model m = multibody::loadLinkage(kExamples + "classical/fourbar9.linkage");
  const synth::PathIndex idx = synth::buildPathIndex(m, smallSet(5, 200));
  const synth::PathDesigns drawn = synth::drawPathDesigns(m, smallSet(5, 200), false);
  const synth::DesignSpace d = synth::DesignSpace::all(m);
  multibody::Simulator sim(m, {});
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int checked = 0;
  for (size_t i = 0; i < drawn.designs.size() && checked < 12; i += 13) {
    const double scale = 0.6 + 0.3 * (u(rng) + 1.0);  // within the box for most designs
    const std::vector<double> p = moved(drawn.designs[i].params, scale, 2.0 * u(rng), 10.0 * u(rng), 10.0 * u(rng));
    const multibody::SimulationResult r = sim.run(p);
    if (!r.summary.ok()) continue;  // a scaled design the box clips
    const auto S = static_cast<size_t>(r.points.rows() - 1);
    std::vector<double> x(r.points.col(0).data(), r.points.col(0).data() + S), y(r.points.col(1).data(), r.points.col(1).data() + S);
    const synth::PathEstimates e = synth::nearestPathDesigns(idx, m, d.index, d.lower, d.upper, x, y, 3);
    REQUIRE(e.designs.size() == 3);
    INFO("design " << i << ", scale " << scale);
    for (int k = 0; k < 6; ++k)
      CHECK(e.designs[0][static_cast<size_t>(k)] ==
            doctest::Approx(std::clamp(p[static_cast<size_t>(k)], d.lower[static_cast<size_t>(k)], d.upper[static_cast<size_t>(k)]))
                .epsilon(1e-5));
    for (int k = 6; k < 9; ++k) CHECK(e.designs[0][static_cast<size_t>(k)] == doctest::Approx(0.5 * (d.lower[static_cast<size_t>(k)] + d.upper[static_cast<size_t>(k)])));
    ++checked;
  }
  CHECK(checked == 12);
}

TEST_CASE("path index: the file round-trips, and cut, foreign and another model's files are clear errors") {
  const multibody::Model m = multibody::loadLinkage(kExamples + "classical/fourbar9.linkage");
  const synth::PathIndex idx = synth::buildPathIndex(m, smallSet(6, 40));
  const std::string dir = (std::filesystem::temp_directory_path() / "mechsynth_test_path_index").string();
  std::filesystem::create_directories(dir);
  const std::string file = dir + "/i.msidx";
  synth::savePathIndex(file, idx);
  const synth::PathIndex back = synth::loadPathIndex(file);
  CHECK(back.model_identity == idx.model_identity);
  CHECK(back.descriptors == idx.descriptors);
  CHECK(back.shapes == idx.shapes);
  CHECK(back.design == idx.design);
  CHECK(back.sized == idx.sized);
  CHECK_NOTHROW(synth::requireIndexFor(back, m));
  const auto bytes = std::filesystem::file_size(file);
  std::filesystem::resize_file(file, bytes - 100);
  CHECK_THROWS_WITH_AS(synth::loadPathIndex(file), doctest::Contains("truncated or corrupt"), std::runtime_error);
  std::ofstream(dir + "/foreign.msidx") << "x,y\n1,2\n";
  CHECK_THROWS_WITH_AS(synth::loadPathIndex(dir + "/foreign.msidx"), doctest::Contains("not a mechsynth path index"),
                       std::runtime_error);
  CHECK_THROWS_AS(synth::loadPathIndex(dir + "/missing.msidx"), std::invalid_argument);
  const multibody::Model paper = multibody::loadLinkage(kExamples + "fourbar_paper.linkage");
  CHECK_THROWS_WITH_AS(synth::requireIndexFor(back, paper), doctest::Contains("another model"), std::invalid_argument);
  std::filesystem::remove_all(dir);
}

TEST_CASE("path index: one-shot estimates of 10-point exact paths of indexed designs, moved, complete the cycle and lie near") {
  const multibody::Model m = multibody::loadLinkage(kExamples + "classical/fourbar9.linkage");
  const synth::PathIndex idx = synth::buildPathIndex(m, smallSet(7, 300));
  const synth::PathDesigns drawn = synth::drawPathDesigns(m, smallSet(7, 300), false);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0), t(0.0, 1.0);
  std::vector<double> relative;  // one-shot RMSE over the path's size
  for (size_t i = 0; i < drawn.designs.size() && relative.size() < 12; i += 23) {
    const std::vector<double> p = moved(drawn.designs[i].params, 1.0, 2.0 * u(rng), 5.0 * u(rng), 5.0 * u(rng));
    std::vector<double> at;
    for (int k = 0; k < 10; ++k) at.push_back(t(rng));
    std::sort(at.begin(), at.end());
    multibody::SimulatorOptions so;
    so.times = {0.0};
    so.times.insert(so.times.end(), at.begin(), at.end());
    const multibody::SimulationResult r = multibody::Simulator(m, so).run(p);
    if (!r.summary.ok()) continue;
    synth::TargetPoints target;
    target.timed = false;
    for (int k = 1; k <= 10; ++k) target.x.push_back(r.points(k, 0)), target.y.push_back(r.points(k, 1));
    const Eigen::RowVector2d mean = r.points.bottomRows(10).leftCols(2).colwise().mean();
    const double size = std::sqrt((r.points.bottomRows(10).leftCols(2).rowwise() - mean).rowwise().squaredNorm().mean());
    synth::TrajectoryObjective f(m, synth::DesignSpace::all(m), target);
    const synth::SynthesisResult res = synth::synthesise(f, synth::Method::Surrogate, synth::SolverOptions{}, nullptr, &idx);
    INFO("design " << i << ": " << res.termination);
    CHECK(res.algorithm == "path index");
    CHECK(res.stop == synth::SynthesisStop::NetworkEstimate);
    CHECK(!res.singular);
    CHECK(res.simulator_calls <= 40);  // 16 candidates, each simulated and placed
    relative.push_back(res.rmse / size);
  }
  REQUIRE(relative.size() == 12);
  std::sort(relative.begin(), relative.end());
  MESSAGE("one-shot RMSE over size: " << relative[0] << " .. " << relative[6] << " .. " << relative[11]);
  CHECK(relative[6] < 0.08);  // median
  CHECK(relative[2] < 0.02);  // a quarter of the paths within 2 % of their size
}
