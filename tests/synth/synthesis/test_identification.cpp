// Identification of physical parameters: `synth`'s local method recovers a
// spring's stiffness and a damper's coefficient from a simulated free motion
// (its sensitivities to k and c come exact from IDAS like the geometric
// ones), on the free slider-crank example and on a damped pendulum, each at
// seeded true values drawn in the ranges and from the centre of the ranges:
// the fit's RMSE within 1e-6 of the motion's size, k and c within 1e-5.
#include <doctest/doctest.h>

#include <random>

#include "mechsynth/multibody/format/linkage_format.hpp"
#include "mechsynth/synth/synthesis/standard_errors.hpp"
#include "mechsynth/synth/synthesis/synthesis.hpp"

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

// The standard errors' meaning, checked by what they predict: the spread of
// the estimates over many noisy measurements of one motion. 24 noise draws
// (sigma 0.5 mm on each coordinate) on each of three seeds: the sample
// standard deviation of k and of c against the mean reported error, within
// a factor [0.6, 1.6] (that of 24 draws lies within about 0.7 to 1.3 of the
// true one at two sigma).
TEST_CASE("identification: the standard errors predict the spread of the estimates over noisy motions" *
          doctest::test_suite("slow")) {
  const multibody::Model m = multibody::parseLinkage(kDampedPendulum, "damped_pendulum.linkage");
  const int ik = m.findParameter("k")->value, ic = m.findParameter("c")->value;
  std::vector<double> truth = m.nominal();
  truth[static_cast<size_t>(ik)] = 42.0, truth[static_cast<size_t>(ic)] = 0.8;
  multibody::Simulator sim(m, {});
  const auto run = sim.run(truth);
  REQUIRE(run.summary.ok());
  synth::DesignSpace design = synth::DesignSpace::all(m);
  design.index = {ik, ic};
  design.lower = {5, 0.05};
  design.upper = {80, 2};
  for (const std::uint64_t seed : {7u, 8u, 9u}) {  // three noise streams: no one seed's luck
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> noise(0.0, 0.5);
    const int draws = 24;
    std::vector<double> ks, cs;
    double errK = 0, errC = 0;
    for (int d = 0; d < draws; ++d) {
      synth::TargetPoints target;
      for (Eigen::Index k = 0; k < run.points.rows(); ++k)
        target.t.push_back(run.t(k)), target.x.push_back(run.points(k, 0) + noise(rng)),
            target.y.push_back(run.points(k, 1) + noise(rng));
      synth::TrajectoryObjective f(m, design, target);
      const auto r = synth::synthesise(f, synth::Method::Local, synth::SolverOptions{});
      const auto se = synth::standardErrors(f, r.design);
      REQUIRE(se);
      ks.push_back(r.design[0]), cs.push_back(r.design[1]);
      errK += (*se)[0] / draws, errC += (*se)[1] / draws;
    }
    auto deviation = [](const std::vector<double>& v) {
      double mean = 0, s = 0;
      for (double x : v) mean += x / static_cast<double>(v.size());
      for (double x : v) s += (x - mean) * (x - mean) / static_cast<double>(v.size() - 1);
      return std::sqrt(s);
    };
    const double spreadK = deviation(ks), spreadC = deviation(cs);
    MESSAGE("seed " << seed << ": k spread " << spreadK << ", mean standard error " << errK << "; c spread " << spreadC
                    << ", " << errC);
    CHECK(spreadK / errK > 0.6);
    CHECK(spreadK / errK < 1.6);
    CHECK(spreadC / errC > 0.6);
    CHECK(spreadC / errC < 1.6);
  }
}

TEST_CASE("identification: no standard errors for a path, and none where the Jacobian loses rank") {
  const multibody::Model m = multibody::parseLinkage(kDampedPendulum, "damped_pendulum.linkage");
  const auto run = multibody::Simulator(m, {}).run(m.nominal());
  REQUIRE(run.summary.ok());
  synth::TargetPoints path;
  path.timed = false;
  for (Eigen::Index k = 0; k < run.points.rows(); k += 60) path.x.push_back(run.points(k, 0)), path.y.push_back(run.points(k, 1));
  synth::DesignSpace design = synth::DesignSpace::all(m);
  synth::TrajectoryObjective untimed(m, design, path);
  CHECK_FALSE(synth::standardErrors(untimed, untimed.withInstants(m.nominal())));
  // a variable the motion does not depend on: J^T J singular
  const multibody::Model idle = multibody::parseLinkage(std::string(kDampedPendulum) + "param unused = 1 in [0, 2]\n", "idle");
  synth::TargetPoints timed;
  for (Eigen::Index k = 0; k < run.points.rows(); ++k)
    timed.t.push_back(run.t(k)), timed.x.push_back(run.points(k, 0)), timed.y.push_back(run.points(k, 1));
  synth::DesignSpace both = synth::DesignSpace::all(idle);
  both.index = {idle.findParameter("k")->value, idle.findParameter("unused")->value};
  both.lower = {5, 0};
  both.upper = {80, 2};
  synth::TrajectoryObjective flat(idle, both, timed);
  CHECK_FALSE(synth::standardErrors(flat, std::vector<double>{30, 1}));
  both.index.pop_back(), both.lower.pop_back(), both.upper.pop_back();
  synth::TrajectoryObjective alone(idle, both, timed);
  CHECK(synth::standardErrors(alone, std::vector<double>{30}));
}
