// The reference four-bar through IDAS against the independent closed form:
// trajectory within 1e-6 mm, sensitivities within 1e-6 of the Jacobian's
// norm, and against central differences of whole runs.
#include <doctest/doctest.h>

#include <random>

#include "multibody/derivative_check.hpp"
#include "multibody/simulator.hpp"
#include "synth/fourbar_closed_form.hpp"
#include "synth/paper_case.hpp"

using namespace mechsynth;
using namespace mechsynth::multibody;

TEST_CASE("reference four-bar: trajectory and sensitivities match the closed form on 60 random sets") {
  const Model model = synth::paperFourBar();
  CHECK(model.analysis() == Analysis::Kinematic);
  CHECK(model.dof() == 0);
  std::mt19937_64 rng(2023);
  const auto sets = synth::sampleValidPaperSets(rng, 60);
  SimulatorOptions opt;
  opt.sensitivities = true;
  Simulator sim(model, opt);
  const synth::FourBarClosedForm cf;
  double worstE = 0.0, worstJ = 0.0;
  for (const auto& p : sets) {
    const SimulationResult r = sim.run(p);
    REQUIRE_MESSAGE(r.summary.ok(), r.summary.briefReport());
    REQUIRE(r.points.rows() == synth::kPaperSamples);
    Eigen::MatrixXd E, J;
    REQUIRE(cf.trajectoryJacobian(p, E, J));
    worstE = std::max(worstE, (r.points - E).cwiseAbs().maxCoeff());
    double jnorm = J.norm(), err = 0.0;
    for (int k = 0; k < 6; ++k)
      for (int s = 0; s < synth::kPaperSamples; ++s)
        for (int c = 0; c < 2; ++c) err = std::max(err, std::abs(r.dpoints[static_cast<size_t>(k)](s, c) - J(2 * s + c, k)));
    worstJ = std::max(worstJ, err / (jnorm / std::sqrt(static_cast<double>(J.size()))));
  }
  MESSAGE("max |E - E_cf| = " << worstE << " mm; max sensitivity error / rms |J| = " << worstJ);
  CHECK(worstE < 1e-6);
  CHECK(worstJ < 1e-6);
}

TEST_CASE("reference four-bar: sensitivities agree with central differences of whole runs") {
  const Model model = synth::paperFourBar();
  std::mt19937_64 rng(7);
  for (const auto& p : synth::sampleValidPaperSets(rng, 5)) {
    SimulatorOptions opt;
    opt.rtol = 1e-11;
    opt.atol = 1e-11;
    const DerivativeCheck d = checkDerivatives(model, p, opt, 1e-4);
    REQUIRE(d.ok);
    MESSAGE(d.report());
    CHECK(d.relative() < 1e-6);
  }
}

TEST_CASE("reference four-bar: sparse KLU and dense solvers give the same trajectory") {
  const Model model = synth::paperFourBar();
  SimulatorOptions dense, sparse;
  dense.linear_solver = LinearSolverKind::Dense;
  sparse.linear_solver = LinearSolverKind::Sparse;
  dense.sensitivities = sparse.sensitivities = true;
  Simulator a(model, dense), b(model, sparse);
  std::mt19937_64 rng(3);
  for (const auto& p : synth::sampleValidPaperSets(rng, 5)) {
    const auto ra = a.run(p), rb = b.run(p);
    REQUIRE(ra.summary.ok());
    REQUIRE(rb.summary.ok());
    CHECK((ra.points - rb.points).cwiseAbs().maxCoeff() < 1e-7);
    CHECK((ra.dpoints[3] - rb.dpoints[3]).cwiseAbs().maxCoeff() < 1e-6);
  }
}
