// Dynamic analysis (GGL index-2 form) against closed forms and conservation
// laws: a compound pendulum's large-amplitude period (elliptic integral),
// energy of a double pendulum and of a four-bar swinging under gravity,
// a spring and a torque (work-energy), and constraint drift.
#include <doctest/doctest.h>

#include "closed_forms.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "mechsynth/multibody/builder/model_builder.hpp"
#include "mechsynth/multibody/dae/constraints.hpp"
#include "mechsynth/multibody/analysis/energy.hpp"
#include "mechsynth/multibody/format/linkage_format.hpp"
#include "mechsynth/multibody/integrator/simulator.hpp"

using namespace mechsynth::multibody;

namespace {

constexpr double kG = 9810.0;  // mm/s^2


std::vector<double> uniformTimes(double t1, int n) {
  std::vector<double> t;
  for (int k = 0; k < n; ++k) t.push_back(t1 * k / (n - 1));
  return t;
}

struct EnergyReport {
  double max_drift = 0.0;     // max |E(t) - E(0)| - work of torques
  double max_kinetic = 0.0;
  double max_phi = 0.0;       // max |Phi| at the outputs
  double dissipated = 0.0;
};

EnergyReport energy(const Model& m, const SimulationResult& r) {
  const std::vector<double> p = m.nominal();
  const EnergyBalance b = energyBalance(m, p, r);
  EnergyReport e{b.max_drift, b.max_kinetic, 0.0, b.dissipated};
  const Geometry g = computeGeometry(m, p, {});
  const Constraints c(m);
  Eigen::VectorXd phi(m.nc());
  for (Eigen::Index k = 0; k < r.t.size(); ++k) {
    const Eigen::VectorXd q = r.q.row(k).transpose();
    Frames<double> fr;
    c.frames(q.data(), fr);
    c.phi(g.value, q.data(), fr, r.t(k), phi.data());
    e.max_phi = std::max(e.max_phi, phi.cwiseAbs().maxCoeff());
  }
  return e;
}

SimulatorOptions tight(double t1, int n) {
  SimulatorOptions o;
  o.rtol = 1e-11;
  o.times = uniformTimes(t1, n);
  return o;
}

Model pendulum(double L, double theta0, double m, double Jc) {
  ModelBuilder b;
  const auto O = b.addPoint("O", {0.0, 0.0});
  const auto C = b.addPoint("C", {L * std::sin(theta0), -L * std::cos(theta0)});
  const auto rod = b.addBody("rod", {O, C}, MassProperties{m, Jc, b.point(C)});
  b.addRevolute("pivot", O, kGround, rod);
  b.setGravity({0.0, -kG});
  return b.build();
}

}  // namespace

TEST_CASE("compound pendulum: large-amplitude period matches the elliptic-integral closed form") {
  const double L = 1000.0, theta0 = 120.0 * M_PI / 180.0, m = 2.0, Jc = 0.1 * m * L * L;
  const Model model = pendulum(L, theta0, m, Jc);
  CHECK(model.analysis() == Analysis::Dynamic);
  CHECK(model.dof() == 1);
  // T = 4 sqrt(I_O / (m g L)) K(sin(theta0 / 2)), I_O = Jc + m L^2
  const double period = 4.0 * std::sqrt((Jc + m * L * L) / (m * kG * L)) * mechsynth::testing::ellipticK(std::sin(theta0 / 2.0));
  Simulator sim(model, tight(2.2 * period, 4001));
  const SimulationResult r = sim.run(model.nominal());
  REQUIRE_MESSAGE(r.summary.ok(), r.summary.briefReport());
  // Upward crossings of the bottom (phi = -pi/2) located on the cubic Hermite
  // interpolant of (phi, omega) between samples.
  std::vector<double> crossings;
  for (Eigen::Index k = 0; k + 1 < r.t.size(); ++k) {
    const double h = r.t(k + 1) - r.t(k);
    const double f0 = r.q(k, 2) + M_PI / 2, f1 = r.q(k + 1, 2) + M_PI / 2;
    const double d0 = r.v(k, 2) * h, d1 = r.v(k + 1, 2) * h;
    if (!(f0 < 0.0 && f1 >= 0.0)) continue;
    auto H = [&](double s) {
      const double s2 = s * s, s3 = s2 * s;
      return (2 * s3 - 3 * s2 + 1) * f0 + (s3 - 2 * s2 + s) * d0 + (-2 * s3 + 3 * s2) * f1 + (s3 - s2) * d1;
    };
    double lo = 0.0, hi = 1.0;
    for (int it = 0; it < 60; ++it) (H(0.5 * (lo + hi)) < 0.0 ? lo : hi) = 0.5 * (lo + hi);
    crossings.push_back(r.t(k) + 0.5 * (lo + hi) * h);
  }
  REQUIRE(crossings.size() >= 2);
  const double measured = crossings[1] - crossings[0];
  MESSAGE("period: closed form " << period << " s, simulated " << measured << " s, relative error "
                                 << std::abs(measured - period) / period);
  CHECK(std::abs(measured - period) / period < 1e-6);
  const EnergyReport e = energy(model, r);
  CHECK(e.max_drift / e.max_kinetic < 1e-6);
  CHECK(e.max_phi < 1e-8);
  // the balance's series at each sample against the closed forms: T = I_O w^2 / 2, V - V0 = m g (y - y0)
  const EnergyBalance b = energyBalance(model, model.nominal(), r);
  REQUIRE(b.kinetic.size() == r.t.size());
  double worst = 0.0;
  for (Eigen::Index k = 0; k < r.t.size(); ++k) {
    const double T = 0.5 * (Jc + m * L * L) * r.v(k, 2) * r.v(k, 2), dV = m * kG * (r.q(k, 1) - r.q(0, 1));
    worst = std::max({worst, std::abs(b.kinetic(k) - T), std::abs(b.potential(k) - b.potential(0) - dV), std::abs(b.lost(k))});
  }
  MESSAGE("energy series against the closed forms: worst " << worst / b.max_kinetic << " of the largest kinetic energy");
  CHECK(worst / b.max_kinetic < 1e-9);
}

TEST_CASE("double pendulum: energy conserved over 10 s, constraints held") {
  ModelBuilder b;
  const auto O = b.addPoint("O", {0.0, 0.0});
  const auto A = b.addPoint("A", {500.0, 0.0});
  const auto B = b.addPoint("B", {500.0 + 400.0 * std::cos(0.5), 400.0 * std::sin(0.5)});
  const auto upper = b.addBody("upper", {O, A}, MassProperties{1.0, 1.0 * 500 * 500 / 12.0, std::nullopt});
  const auto lower = b.addBody("lower", {A, B}, MassProperties{0.8, 0.8 * 400 * 400 / 12.0, std::nullopt});
  b.addRevolute("O", O, kGround, upper);
  b.addRevolute("A", A, upper, lower);
  b.setGravity({0.0, -kG});
  const Model model = b.build();
  CHECK(model.dof() == 2);
  Simulator sim(model, tight(10.0, 2001));
  const SimulationResult r = sim.run(model.nominal());
  REQUIRE_MESSAGE(r.summary.ok(), r.summary.briefReport());
  const EnergyReport e = energy(model, r);
  MESSAGE("double pendulum: energy drift / max kinetic = " << e.max_drift / e.max_kinetic << ", max |Phi| = "
                                                           << e.max_phi << " mm; " << r.summary.briefReport());
  CHECK(e.max_drift / e.max_kinetic < 1e-6);
  CHECK(e.max_phi < 1e-8);
}

namespace {
Model swingingFourBar(bool withSpringAndTorque, double damping = 0.0) {
  ModelBuilder b;
  const auto O1 = b.addPoint("O1", {0.0, 0.0});
  const auto O2 = b.addPoint("O2", {270.0, 40.0});
  const auto A = b.addPoint("A", {70.0, 120.0});
  const auto B = b.addPoint("B", {270.0, 120.0});
  const auto crank = b.addBody("crank", {O1, A}, MassProperties{0.3, 0.3 * 140 * 140 / 12.0, std::nullopt});
  const auto coupler = b.addBody("coupler", {A, B}, MassProperties{0.6, 0.6 * 200 * 200 / 12.0, std::nullopt});
  const auto rocker = b.addBody("rocker", {O2, B}, MassProperties{0.2, 0.2 * 80 * 80 / 12.0, std::nullopt});
  b.addRevolute("O1", O1, kGround, crank);
  b.addRevolute("A", A, crank, coupler);
  b.addRevolute("B", B, coupler, rocker);
  b.addRevolute("O2", O2, rocker, kGround);
  b.setGravity({0.0, -kG});
  if (withSpringAndTorque) {
    const auto S = b.addPoint("S", {100.0, 200.0});
    (void)S;
    b.addSpringDamper({"spring", A, S, coupler, kGround, 5.0, damping, Expr(60.0)});
    b.addTorque("motor", crank, 2000.0);
  }
  return b.build();
}
}  // namespace

TEST_CASE("four-bar swinging under gravity: energy conserved over 10 s") {
  const Model model = swingingFourBar(false);
  CHECK(model.dof() == 1);
  Simulator sim(model, tight(10.0, 2001));
  const SimulationResult r = sim.run(model.nominal());
  REQUIRE_MESSAGE(r.summary.ok(), r.summary.briefReport());
  const EnergyReport e = energy(model, r);
  MESSAGE("four-bar: energy drift / max kinetic = " << e.max_drift / e.max_kinetic << ", max |Phi| = " << e.max_phi);
  CHECK(e.max_drift / e.max_kinetic < 1e-6);
  CHECK(e.max_phi < 1e-8);
}

TEST_CASE("four-bar with a spring and a torque: work-energy balance, damping dissipates") {
  const Model model = swingingFourBar(true);
  Simulator sim(model, tight(2.0, 801));
  const SimulationResult r = sim.run(model.nominal());
  REQUIRE_MESSAGE(r.summary.ok(), r.summary.briefReport());
  const EnergyReport e = energy(model, r);
  MESSAGE("spring + torque: |E - E0 - work| / max kinetic = " << e.max_drift / e.max_kinetic);
  CHECK(e.max_drift / e.max_kinetic < 1e-6);

  // With a damper the balance counts what it dissipated (Simpson's rule on
  // the samples: 2001 of them keep the quadrature's error below 1e-7).
  const Model damped = swingingFourBar(true, 0.5);
  Simulator simd(damped, tight(2.0, 2001));
  const SimulationResult rd = simd.run(damped.nominal());
  REQUIRE(rd.summary.ok());
  const EnergyReport ed = energy(damped, rd);
  MESSAGE("damped: |E - E0 - work + dissipated| / max kinetic = " << ed.max_drift / ed.max_kinetic
                                                                   << ", dissipated / max kinetic = " << ed.dissipated / ed.max_kinetic);
  CHECK(ed.dissipated / ed.max_kinetic > 1e-2);  // the damper takes energy out
  CHECK(ed.max_drift / ed.max_kinetic < 1e-6);
}

TEST_CASE("dynamic analysis: sensitivities agree with central differences") {
  const Model model = [] {
    ModelBuilder b;
    const Expr L = b.addParameter("L", 800.0, 500.0, 1000.0);
    const Expr a = b.addParameter("a", 1.0, 0.5, 1.5);
    const auto O = b.addPoint("O", {0.0, 0.0});
    const auto C = b.addPoint("C", {L * sin(a), -L * cos(a)});
    const auto rod = b.addBody("rod", {O, C}, MassProperties{1.0, 5e4, std::nullopt});
    b.addRevolute("pivot", O, kGround, rod);
    b.setGravity({0.0, -kG});
    b.addOutput(C);
    b.setSpan({0.0, 1.0, 201});
    return b.build();
  }();
  SimulatorOptions o;
  o.rtol = 1e-11;
  o.sensitivities = true;
  Simulator sim(model, o);
  const SimulationResult r = sim.run(model.nominal());
  INFO(r.summary.cause << " at " << r.summary.t_end);
  REQUIRE(r.summary.ok());
  // central differences of whole runs
  o.sensitivities = false;
  Simulator plain(model, o);
  for (int k = 0; k < 2; ++k) {
    std::vector<double> pp = model.nominal(), pm = model.nominal();
    const double h = k == 0 ? 0.05 : 5e-5;
    pp[static_cast<size_t>(k)] += h;
    pm[static_cast<size_t>(k)] -= h;
    const Eigen::MatrixXd fd = (plain.run(pp).points - plain.run(pm).points) / (2 * h);
    const double err = (fd - r.dpoints[static_cast<size_t>(k)]).cwiseAbs().maxCoeff();
    const double scale = r.dpoints[static_cast<size_t>(k)].cwiseAbs().maxCoeff();
    MESSAGE("parameter " << k << ": max |sens - fd| = " << err << " of " << scale);
    CHECK(err / scale < 1e-5);
  }
}

// A rod pivoted at one end, a long vertical spring-damper at its tip (no
// gravity): for small angles a linear oscillator, I_O th'' + c L^2 th' +
// k L^2 th = tau + k L delta, with its closed form. The spring's free length
// is delta shorter than its length at t = 0 and the rod starts at rest, so
// th(t) = th_eq (1 - e^{-z w t} (cos w_d t + z / sqrt(1 - z^2) sin w_d t)).
// The geometric nonlinearity is O(th^2) relative: 1e-8 at th_eq = 1e-4.
TEST_CASE("spring, damper and torque against the linear oscillator's closed form (period, decay, equilibrium)") {
  const double L = 100, m = 1, J = m * L * L / 12, IO = J + m * L * L / 4, k = 1.0, H = 1000;
  struct Case {
    double c, delta, tau;
  };
  for (const Case cs : {Case{0.0, 0.01, 0.0}, Case{0.1, 0.01, 0.0}, Case{0.05, 0.0, 1.0}}) {
    std::ostringstream f;
    f.precision(17);
    f << "units length mm  angle rad  time s  mass kg\npoint O = (0, 0)\npoint T = (" << L << ", 0)\npoint S = (" << L
      << ", " << H << ")\nbody rod O T mass " << m << " inertia " << J << "\nrevolute O ground rod\n"
      << "spring s T@rod S@ground stiffness " << k << " damping " << cs.c << " length " << H - cs.delta << "\n";
    if (cs.tau != 0) f << "torque motor rod " << cs.tau << "\n";
    f << "simulate t = 0 .. 10  samples 1001\noutput T\n";
    const Model model = parseLinkage(f.str());
    SimulatorOptions o;
    o.rtol = 1e-12;
    const SimulationResult r = Simulator(model, o).run(model.nominal());
    REQUIRE_MESSAGE(r.summary.ok(), r.summary.briefReport());
    const double w = std::sqrt(k * L * L / IO), z = cs.c * L * L / (2 * std::sqrt(k * L * L * IO));
    const double wd = w * std::sqrt(1 - z * z), thEq = (cs.tau + k * L * cs.delta) / (k * L * L);
    double worst = 0;
    for (Eigen::Index i = 0; i < r.t.size(); ++i) {
      const double t = r.t(i);
      const double th = thEq * (1 - std::exp(-z * w * t) * (std::cos(wd * t) + z / std::sqrt(1 - z * z) * std::sin(wd * t)));
      worst = std::max(worst, std::abs(r.q(i, 2) - th));
    }
    MESSAGE("c = " << cs.c << ", tau = " << cs.tau << ": max |th - closed form| / th_eq = " << worst / thEq
                   << " (period " << 2 * M_PI / wd << " s, decay rate " << z * w << " /s)");
    CHECK(worst / thEq < 5e-6);  // 4e-7 to 8e-7 measured at rtol 1e-12 (4.5e-6 at 1e-11: integration error)
  }
}
