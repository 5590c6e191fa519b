// Inverse dynamics of fully driven runs against a closed form and against
// the power balance tau w = dE/dt.
#include <doctest/doctest.h>

#include <cmath>

#include "mechsynth/multibody/analysis/inverse_dynamics.hpp"
#include "mechsynth/multibody/builder/model_builder.hpp"
#include "mechsynth/multibody/integrator/simulator.hpp"

using namespace mechsynth::multibody;

TEST_CASE("a driven bar in gravity needs tau = J_O alpha + m g r_c cos(theta)") {
  // uniform bar O-P of length 400 mm, centre of mass at 200 mm, driven by a harmonic law
  const double m = 1.5, L = 400, Jc = m * L * L / 12, g = 9810, rc = L / 2;
  for (const MotionLaw& law : {MotionLaw::constantSpeed(2.0), MotionLaw::harmonic(0.8, 3.0, 0.2)}) {
    ModelBuilder b;
    const auto O = b.addPoint("O", {0.0, 0.0});
    const auto P = b.addPoint("P", {L * std::cos(0.3), L * std::sin(0.3)});
    const auto bar = b.addBody("bar", {O, P}, MassProperties{m, Jc, std::nullopt});
    b.addRevolute("O", O, kGround, bar);
    b.addBodyAngleDriver("motor", bar, law);
    b.setGravity({0.0, -g});
    b.addOutput(P);
    b.setSpan({0.0, 1.0, 51});
    const Model model = b.build();
    REQUIRE(model.analysis() == Analysis::Kinematic);
    Simulator sim(model);
    const SimulationResult r = sim.run(model.nominal());
    REQUIRE(r.summary.ok());
    const Eigen::MatrixXd lambda = kinematicMultipliers(model, model.nominal(), r);
    const Eigen::MatrixXd tau = driverTorques(model, lambda);
    double err = 0.0, scale = 0.0;
    for (Eigen::Index k = 0; k < r.t.size(); ++k) {
      const double t = r.t(k), th = 0.3 + law.derivative(0, t) - law.derivative(0, 0.0);
      const double expected = (Jc + m * rc * rc) * law.derivative(2, t) + m * g * rc * std::cos(th);
      err = std::max(err, std::abs(tau(k, 0) - expected));
      scale = std::max(scale, std::abs(expected));
    }
    MESSAGE("max |tau - closed form| = " << err << " of " << scale);
    CHECK(err / scale < 1e-6);
  }
}

TEST_CASE("a driven four-bar with masses: the driver's power equals the rate of change of energy") {
  auto build = [] {
    ModelBuilder b;
    const auto O1 = b.addPoint("O1", {0.0, 0.0});
    const auto O2 = b.addPoint("O2", {200.0, 40.0});
    const auto A = b.addPoint("A", {70.0, 120.0});
    const auto B = b.addPoint("B", {280.0, 120.0});
    auto mp = [](double m, double J) { return MassProperties{m, J, std::nullopt}; };
    const auto crank = b.addBody("crank", {O1, A}, mp(0.3, 490));
    const auto coupler = b.addBody("coupler", {A, B}, mp(0.6, 2200));
    const auto rocker = b.addBody("rocker", {O2, B}, mp(0.2, 210));
    b.addRevolute("O1", O1, kGround, crank);
    b.addRevolute("A", A, crank, coupler);
    b.addRevolute("B", B, coupler, rocker);
    b.addRevolute("O2", O2, rocker, kGround);
    b.addBodyAngleDriver("motor", crank, MotionLaw::constantSpeed(1.0));
    b.setGravity({0.0, -9810.0});
    b.setSpan({0.0, 1.0, 21});
    return b.build();
  };
  const Model m = build();
  Simulator sim(m);
  const SimulationResult r = sim.run(m.nominal());
  REQUIRE(r.summary.ok());
  const Eigen::MatrixXd tau = driverTorques(m, kinematicMultipliers(m, m.nominal(), r));
  // tau w = d/dt (T + V), by central differences in time on a fine run.
  SimulatorOptions fine;
  for (int k = 0; k <= 2000; ++k) fine.times.push_back(k / 2000.0);
  Simulator simf(m, fine);
  const SimulationResult rf = simf.run(m.nominal());
  REQUIRE(rf.summary.ok());
  const Eigen::MatrixXd tauf = driverTorques(m, kinematicMultipliers(m, m.nominal(), rf));
  // energy E(t) = sum 1/2 m |v_c|^2 + 1/2 J w^2 + m g y_c with the centroid of the two points
  auto energy = [&](Eigen::Index k) {
    const double masses[3] = {0.3, 0.6, 0.2}, J[3] = {490, 2200, 210};
    const double half[3][2] = {{35, 60}, {105, 0}, {40, 40}};  // centroid offsets in each body frame
    double E = 0.0;
    for (int b = 0; b < 3; ++b) {
      const double phi = rf.q(k, 3 * b + 2), w = rf.v(k, 3 * b + 2);
      const double c = std::cos(phi), s = std::sin(phi);
      const double lx = std::hypot(half[b][0], half[b][1]);  // centroid on the x axis of the frame
      const double cy = rf.q(k, 3 * b + 1) + s * lx;
      const double vx = rf.v(k, 3 * b) - s * lx * w, vy = rf.v(k, 3 * b + 1) + c * lx * w;
      E += 0.5 * masses[b] * (vx * vx + vy * vy) + 0.5 * J[b] * w * w + masses[b] * 9810.0 * cy;
    }
    return E;
  };
  double err = 0.0, scale = 0.0;
  for (Eigen::Index k = 1; k < 2000; ++k) {
    const double dE = (energy(k + 1) - energy(k - 1)) / (rf.t(k + 1) - rf.t(k - 1));
    const double power = tauf(k, 0) * rf.v(k, 2);
    err = std::max(err, std::abs(power - dE));
    scale = std::max(scale, std::abs(power));
  }
  MESSAGE("power balance: max |tau w - dE/dt| = " << err << " of " << scale);
  CHECK(err / scale < 1e-4);
  CHECK(tau.rows() == 21);
}

TEST_CASE("a slider pushed up an incline needs F = m (s'' - g . u) along the axis, and the guide carries the rest") {
  // a block on a guide at angle a, its slide s = c t^2 prescribed; gravity (0, -g)
  const double m = 2.0, g = 9810, c = 10.0;
  for (const double a_deg : {0.0, 30.0, 75.0}) {
    ModelBuilder b;
    const double a = a_deg * M_PI / 180.0;
    const auto B = b.addPoint("B", {10.0, 20.0});
    const auto C = b.addPoint("C", {10.0 + 50.0 * std::cos(a + 0.4), 20.0 + 50.0 * std::sin(a + 0.4)});
    const auto block = b.addBody("block", {B, C}, MassProperties{m, 100.0, std::nullopt});
    const auto guide = b.addPrismatic("B", B, kGround, block, Expr(a));
    b.addSlideDriver("push", guide, MotionLaw::polynomial({0.0, 0.0, c}));
    b.setGravity({0.0, -g});
    b.addOutput(C);
    b.setSpan({0.0, 1.0, 21});
    const Model model = b.build();
    REQUIRE(model.analysis() == Analysis::Kinematic);
    Simulator sim(model);
    const SimulationResult r = sim.run(model.nominal());
    REQUIRE(r.summary.ok());
    REQUIRE(r.summary.driver_slides == std::vector<bool>{true});
    CHECK(r.summary.driver_positions[0] == doctest::Approx(c).epsilon(1e-9));  // s(1) = c
    const Eigen::MatrixXd tau = driverTorques(model, kinematicMultipliers(model, model.nominal(), r));
    const double expected = m * (2 * c + g * std::sin(a));  // m s'' - m g . u with u = (cos a, sin a)
    CHECK((tau.col(0).array() - expected).abs().maxCoeff() < 1e-6 * expected);
  }
}
