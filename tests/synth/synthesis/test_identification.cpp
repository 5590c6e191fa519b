// Identification of physical parameters: `synth`'s local method recovers a
// spring's stiffness and a damper's coefficient from a simulated free motion
// (its sensitivities to k and c come exact from IDAS like the geometric
// ones), on the free slider-crank example and on a damped pendulum, each at
// seeded true values drawn in the ranges and from the centre of the ranges:
// the fit's RMSE within 1e-6 of the motion's size, k and c within 1e-5.
#include <doctest/doctest.h>

#include <random>

#include "multibody/format/linkage_format.hpp"
#include "synth/synthesis/synthesis.hpp"

using namespace mechsynth;

namespace {

const char* kDampedPendulum = R"(units length mm angle deg time s mass kg
param k = 30 in [5, 80]
param c = 0.5 in [0.05, 2]
point O = (0, 0)
point T = (200, -150)
point G = (350, 0)
body rod O T mass 1 inertia 1 * 250 * 250 / 12
revolute O ground rod
spring hold T@rod G@ground stiffness k damping c length 150
gravity (0, -9810)
initial rod rate = 90
simulate t = 0 .. 3 samples 601
output T
)";

/// The RMS distance of the target's points from their centroid [length].
double motionSize(const synth::TargetPoints& t) {
  const auto n = static_cast<double>(t.x.size());
  double cx = 0, cy = 0, s = 0;
  for (size_t k = 0; k < t.x.size(); ++k) cx += t.x[k] / n, cy += t.y[k] / n;
  for (size_t k = 0; k < t.x.size(); ++k) s += ((t.x[k] - cx) * (t.x[k] - cx) + (t.y[k] - cy) * (t.y[k] - cy)) / n;
  return std::sqrt(s);
}

void identify(const multibody::Model& m, std::uint64_t seed) {
  const int ik = m.findParameter("k")->value, ic = m.findParameter("c")->value;
  std::mt19937_64 rng(seed);
  for (int trial = 0; trial < 3; ++trial) {
    std::vector<double> truth = m.nominal();
    for (int j : {ik, ic}) {
      const auto& q = m.parameters()[static_cast<size_t>(j)];
      truth[static_cast<size_t>(j)] = std::uniform_real_distribution<double>(q.lower, q.upper)(rng);
    }
    multibody::Simulator sim(m, {});
    const auto run = sim.run(truth);
    REQUIRE(run.summary.ok());
    synth::TargetPoints target;
    for (Eigen::Index k = 0; k < run.points.rows(); ++k)
      target.t.push_back(run.t(k)), target.x.push_back(run.points(k, 0)), target.y.push_back(run.points(k, 1));
    synth::DesignSpace design = synth::DesignSpace::all(m);
    design.index = {ik, ic};
    design.lower = {m.parameters()[static_cast<size_t>(ik)].lower, m.parameters()[static_cast<size_t>(ic)].lower};
    design.upper = {m.parameters()[static_cast<size_t>(ik)].upper, m.parameters()[static_cast<size_t>(ic)].upper};
    synth::TrajectoryObjective f(m, design, target);
    synth::SolverOptions o;  // from the centre of the ranges
    const auto r = synth::synthesise(f, synth::Method::Local, o);
    const double size = motionSize(target);
    CAPTURE(trial);
    MESSAGE("k = " << truth[static_cast<size_t>(ik)] << ", c = " << truth[static_cast<size_t>(ic)] << ": found k = "
                   << r.parameters[static_cast<size_t>(ik)] << ", c = " << r.parameters[static_cast<size_t>(ic)]
                   << ", RMSE " << r.rmse << " of a motion of size " << size << " (" << r.simulator_calls << " runs)");
    CHECK(r.rmse < 1e-6 * size);
    CHECK(std::abs(r.parameters[static_cast<size_t>(ik)] / truth[static_cast<size_t>(ik)] - 1) < 1e-5);
    CHECK(std::abs(r.parameters[static_cast<size_t>(ic)] / truth[static_cast<size_t>(ic)] - 1) < 1e-5);
  }
}

}  // namespace

TEST_CASE("synth identifies stiffness and damping from a free motion: the dynamic slider-crank" * doctest::test_suite("slow")) {
  identify(multibody::loadLinkage(MECHSYNTH_SOURCE_DIR "/examples/slider_crank_dynamic.linkage"), 41);
}

TEST_CASE("synth identifies stiffness and damping from a free motion: a damped pendulum on a spring") {
  identify(multibody::parseLinkage(kDampedPendulum, "damped_pendulum.linkage"), 42);
}
