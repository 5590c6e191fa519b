// The reference four-bar through IDAS against the independent closed form:
// trajectory within 1e-6 mm, sensitivities within 1e-6 of the Jacobian's
// norm, and against central differences of whole runs.
#include <doctest/doctest.h>

#include <random>

#include "mechsynth/multibody/analysis/derivative_check.hpp"
#include "mechsynth/multibody/integrator/simulator.hpp"
#include "mechsynth/synth/reference/fourbar_closed_form.hpp"
#include "mechsynth/synth/reference/paper_case.hpp"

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

// A start close to (not at) a dead centre: the rates at t0 are large and the
// first steps must be far below the floor that stops crawls into a dead
// centre. Such runs failed at t = 0 with sensitivities on (found as case 27
// of the comparison, where every gradient method stalled at 1e-3 mm).
TEST_CASE("reference four-bar: a start near a dead centre integrates, with sensitivities, at every tolerance") {
  const Model model = synth::paperFourBar();
  const std::vector<double> p{93.45622324874984, 75.7314313984777,  280.5071194072051,
                              79.11483663874156, 209.52541847326893, 77.77367104938799};
  const synth::FourBarClosedForm cf;
  Eigen::MatrixXd E, J;
  REQUIRE(cf.trajectoryJacobian({p[0], p[1], p[2], p[3], p[4], p[5]}, E, J));
  // 3e-11 is near the floor: the sensitivities here are large and Phi_q is
  // ill-conditioned, so below about 1.5e-11 IDAS's error test meets rounding
  // (measured: it fails at 7e-12 and below, with 9 unknowns as with 6).
  for (const double tol : {1e-6, 1e-9, 3e-11}) {
    SimulatorOptions opt;
    opt.rtol = tol;
    opt.sensitivities = true;
    const SimulationResult r = Simulator(model, opt).run(p);
    REQUIRE_MESSAGE(r.summary.ok(), r.summary.briefReport());
    CHECK(r.summary.singularity_measure > 50);  // the start is the most singular instant
    double errJ = 0;
    for (int k = 0; k < 6; ++k)
      for (int s = 0; s < synth::kPaperSamples; ++s)
        for (int c = 0; c < 2; ++c)
          errJ = std::max(errJ, std::abs(r.dpoints[static_cast<size_t>(k)](s, c) - J(2 * s + c, k)));
    const double errE = (r.points - E).cwiseAbs().maxCoeff(), relJ = errJ / J.cwiseAbs().maxCoeff();
    MESSAGE("tol " << tol << ": " << r.summary.steps << " steps, max |E - E_cf| = " << errE
                   << " mm, max |dE/dp - J_cf| / max |J_cf| = " << relJ);
    CHECK(errE < 500 * tol);
    CHECK(relJ < 100 * tol);
  }
}

// Closer still: coupler and rocker 1.45e-6 rad from collinear at t0 (set
// 112145 of the 460,000-set atlas, valid by the closed form). Its first step
// must come down to about 1e-11 s; with IDAS's 10 corrector failures it
// stopped at 4e-11 s and the set was dropped as an integrator failure.
TEST_CASE("reference four-bar: a start 1.45e-6 rad from a dead centre integrates at 1e-6 and 1e-9") {
  const Model model = synth::paperFourBar();
  const std::vector<double> p{127.5697317721325,  81.442147158242648, 310.62017370075057,
                              67.411219832735327, 200.29884114701397, 75.867255943715335};
  const synth::FourBarClosedForm cf;
  Eigen::MatrixXd E;
  REQUIRE(cf.trajectory({p[0], p[1], p[2], p[3], p[4], p[5]}, E));
  for (const double tol : {1e-6, 1e-9}) {
    SimulatorOptions opt = SimulatorOptions::outputsOnly();
    opt.rtol = tol;
    const SimulationResult r = Simulator(model, opt).run(p);
    REQUIRE_MESSAGE(r.summary.ok(), r.summary.briefReport());
    CHECK(r.summary.singularity_measure > 1e4);  // the start is by far the most singular instant
    const double errE = (r.points - E).cwiseAbs().maxCoeff();
    MESSAGE("tol " << tol << ": " << r.summary.steps << " steps, max |E - E_cf| = " << errE << " mm");
    CHECK(errE < 500 * tol);
  }
}

TEST_CASE("reference four-bar: sensitivities agree with central differences of whole runs") {
  const Model model = synth::paperFourBar();
  std::mt19937_64 rng(7);
  for (const auto& p : synth::sampleValidPaperSets(rng, 5)) {
    const DerivativeCheck d = checkDerivatives(model, p);
    MESSAGE(d.report());
    CHECK(d.ok());
    CHECK(d.worstRelativeError() < 1e-7);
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

// Outputs that end a step are the corrector's solution of Phi(q, t) = 0 (one
// Newton iteration from the predictor: its error is quadratic in the
// tolerance), not an interpolant's, so a path's errors are smooth in its
// instants. 37 instants off the paper's grid, 12 random sets; measured,
// interpolated vs ending a step: rtol 1e-6 5.2e-5 vs 2.0e-8 mm, rtol 1e-9
// 2.9e-8 vs 1.1e-13 mm (round-off); sensitivities alike.
TEST_CASE("reference four-bar: outputs that end a step match the closed form to the tolerance squared") {
  const Model model = synth::paperFourBar();
  std::mt19937_64 rng(37);
  const auto sets = synth::sampleValidPaperSets(rng, 12);
  const synth::FourBarClosedForm cf(37);
  for (const double tol : {1e-6, 1e-9}) {
    double worst[2][2] = {{0, 0}, {0, 0}};
    for (const bool step_to_outputs : {false, true}) {
      SimulatorOptions opt;
      opt.rtol = tol;
      opt.sensitivities = true;
      opt.times = cf.times();
      opt.step_to_outputs = step_to_outputs;
      Simulator sim(model, opt);
      for (const auto& p : sets) {
        const SimulationResult r = sim.run(p);
        REQUIRE_MESSAGE(r.summary.ok(), r.summary.briefReport());
        Eigen::MatrixXd E, J;
        REQUIRE(cf.trajectoryJacobian(p, E, J));
        double errJ = 0;
        for (int k = 0; k < 6; ++k)
          for (Eigen::Index s = 0; s < E.rows(); ++s)
            for (int c = 0; c < 2; ++c) errJ = std::max(errJ, std::abs(r.dpoints[static_cast<size_t>(k)](s, c) - J(2 * s + c, k)));
        worst[step_to_outputs][0] = std::max(worst[step_to_outputs][0], (r.points - E).cwiseAbs().maxCoeff());
        worst[step_to_outputs][1] = std::max(worst[step_to_outputs][1], errJ / J.cwiseAbs().maxCoeff());
      }
    }
    MESSAGE("rtol " << tol << ", interpolated: " << worst[0][0] << " mm, " << worst[0][1] << " of max |J|; ending a step: "
                    << worst[1][0] << " mm, " << worst[1][1]);
    // about 5x the measured: the tolerance squared times 1e5 mm and 3e4, round-off below
    CHECK(worst[1][0] < 1e5 * tol * tol + 1e-12);
    CHECK(worst[1][1] < 3e4 * tol * tol + 1e-12);
    CHECK(worst[0][0] > 100 * worst[1][0]);  // what the option is for
  }
}
