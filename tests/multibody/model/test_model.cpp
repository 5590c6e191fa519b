// Model building: validation with named errors, DOF from the rank of Phi_q,
// redundant constraints named, expressions and their exact derivatives,
// driver motion laws.
#include <doctest/doctest.h>

#include <cmath>

#include "mechsynth/multibody/model/geometry.hpp"
#include "mechsynth/multibody/builder/model_builder.hpp"
#include "mechsynth/multibody/format/linkage_format.hpp"
#include "mechsynth/multibody/integrator/simulator.hpp"

using namespace mechsynth::multibody;

namespace {
std::string buildError(const ModelBuilder& b) {
  try {
    b.build();
  } catch (const ModelError& e) {
    return e.what();
  }
  return "";
}

// A four-bar O1-A-B-O2 with the given drivers added by `extra`.
template <class F>
ModelBuilder fourBar(F&& extra) {
  ModelBuilder b;
  const auto O1 = b.addPoint("O1", {0.0, 0.0});
  const auto O2 = b.addPoint("O2", {270.0, 40.0});
  const auto A = b.addPoint("A", {70.0, 120.0});
  const auto B = b.addPoint("B", {270.0, 120.0});
  const auto crank = b.addBody("crank", {O1, A});
  const auto coupler = b.addBody("coupler", {A, B});
  const auto rocker = b.addBody("rocker", {O2, B});
  b.addRevolute("O1", O1, kGround, crank);
  const auto jA = b.addRevolute("A", A, crank, coupler);
  b.addRevolute("B", B, coupler, rocker);
  b.addRevolute("O2", O2, rocker, kGround);
  extra(b, crank, coupler, jA);
  return b;
}
}  // namespace

TEST_CASE("expressions evaluate in double and give exact derivatives in dual numbers") {
  const Expr x = Expr::parameter(0), y = Expr::parameter(1);
  const Expr e = sin(x) * y + sqrt(x * x + y) / (y - 1.0) + atan2(y, x) + hypot(x, y);
  const std::vector<double> p{0.7, 3.0};
  const double v = e.eval<double>(std::span<const double>(p));
  const double expect = std::sin(0.7) * 3 + std::sqrt(0.49 + 3) / 2 + std::atan2(3.0, 0.7) + std::hypot(0.7, 3.0);
  CHECK(v == doctest::Approx(expect).epsilon(1e-15));
  const auto d = seedDuals(p, {0, 1});
  const Dual dv = e.eval<Dual>(std::span<const Dual>(d));
  for (int k = 0; k < 2; ++k) {
    std::vector<double> pp = p, pm = p;
    pp[static_cast<size_t>(k)] += 1e-6;
    pm[static_cast<size_t>(k)] -= 1e-6;
    const double fd = (e.eval<double>(std::span<const double>(pp)) - e.eval<double>(std::span<const double>(pm))) / 2e-6;
    CHECK(dv.derivatives()(k) == doctest::Approx(fd).epsilon(1e-8));
  }
  CHECK(e.toString({"x", "y"}).find("atan2(y, x)") != std::string::npos);
  CHECK(!e.isConstant());
  CHECK((Expr(2.0) * 3.0).isConstant());
}

TEST_CASE("degrees of freedom come from the rank of Phi_q") {
  auto free = fourBar([](ModelBuilder&, BodyIndex, BodyIndex, JointIndex) {});
  std::string err = buildError(free);
  CHECK(err.find("needs a mass") != std::string::npos);  // DOF 1 -> dynamic -> masses required
  auto driven = fourBar([](ModelBuilder& b, BodyIndex crank, BodyIndex, JointIndex) {
    b.addBodyAngleDriver("motor", crank, MotionLaw::constantSpeed(1.0));
  });
  const Model m = driven.build();
  CHECK(m.dof() == 0);
  CHECK(m.analysis() == Analysis::Kinematic);
  CHECK(m.nq() == 9);
  CHECK(m.nc() == 9);
}

TEST_CASE("redundant and conflicting constraints are reported by name") {
  auto twice = fourBar([](ModelBuilder& b, BodyIndex crank, BodyIndex, JointIndex) {
    b.addBodyAngleDriver("motor", crank, MotionLaw::constantSpeed(1.0));
    b.addBodyAngleDriver("second motor", crank, MotionLaw::constantSpeed(2.0));
  });
  CHECK(buildError(twice).find("redundant or conflicting constraints: driver 'second motor'") == 0);
  auto relative = fourBar([](ModelBuilder& b, BodyIndex crank, BodyIndex, JointIndex jA) {
    b.addBodyAngleDriver("motor", crank, MotionLaw::constantSpeed(1.0));
    b.addJointAngleDriver("elbow", jA, MotionLaw::constantSpeed(1.0));
  });
  CHECK(buildError(relative).find("driver 'elbow'") != std::string::npos);
}

TEST_CASE("builder errors name what is wrong") {
  ModelBuilder b;
  b.addParameter("a", 1.0, 0.0, 2.0);
  CHECK_THROWS_WITH_AS(b.addParameter("a", 1.0, 0.0, 2.0), "duplicate name 'a'", ModelError);
  CHECK_THROWS_WITH_AS(b.addParameter("c", 5.0, 0.0, 2.0), "parameter 'c': nominal value outside its range", ModelError);
  const auto P = b.addPoint("P", {0.0, 0.0});
  const auto Q = b.addPoint("Q", {1.0, 0.0});
  const auto R = b.addPoint("R", {2.0, 0.0});
  CHECK_THROWS_WITH_AS(b.addBody("one", {P}), "body 'one' needs at least two points (they define its frame)", ModelError);
  const auto bar = b.addBody("bar", {P, Q});
  CHECK_THROWS_WITH_AS(b.addRevolute("j", R, kGround, bar), "revolute 'j': body 'bar' does not carry point 'R'", ModelError);
  b.addBody("loose", {Q, R});
  b.addRevolute("pin", P, kGround, bar);
  CHECK(buildError(b) == "body 'loose' is not connected by any joint");
}

TEST_CASE("harmonic and polynomial drivers impose angle(0) + f(t) - f(0)") {
  for (const MotionLaw& law : {MotionLaw::harmonic(0.3, 5.0, 0.4), MotionLaw::polynomial({1.0, 0.2, -0.5, 0.1})}) {
    auto b = fourBar([&](ModelBuilder& mb, BodyIndex crank, BodyIndex, JointIndex) {
      mb.addBodyAngleDriver("motor", crank, law);
    });
    const Model m = b.build();
    SimulatorOptions o;
    o.times = {0.0, 0.25, 0.5};
    Simulator sim(m, o);
    const SimulationResult r = sim.run(m.nominal());
    REQUIRE(r.summary.ok());
    const double theta0 = std::atan2(120.0, 70.0);
    for (int k = 0; k < 3; ++k)
      CHECK(r.q(k, 2) == doctest::Approx(theta0 + law.derivative(0, r.t(k)) - law.derivative(0, 0.0)).epsilon(1e-9));
    // Joints hold: the coupler's origin (A) is the crank's tip, and B from the
    // coupler (|AB| = 200) meets B from the rocker (|O2 B| = 80).
    const double L1 = std::hypot(70.0, 120.0);
    const auto q = r.q.row(2);
    CHECK(std::hypot(q(3) - L1 * std::cos(q(2)), q(4) - L1 * std::sin(q(2))) < 1e-7);
    const double Bcx = q(3) + 200 * std::cos(q(5)), Bcy = q(4) + 200 * std::sin(q(5));
    const double Brx = q(6) + 80 * std::cos(q(8)), Bry = q(7) + 80 * std::sin(q(8));
    CHECK(std::hypot(Bcx - Brx, Bcy - Bry) < 1e-7);
  }
}

TEST_CASE("simulator options are validated") {
  SimulatorOptions o;
  std::string why;
  CHECK(o.isValid(&why));
  o.rtol = -1;
  CHECK(!o.isValid(&why));
  CHECK(why == "tolerances must be positive (or 0 for the default)");
  o.rtol = 1e-8;
  o.times = {0.0, 1.0, 0.5};
  CHECK(!o.isValid(&why));
  CHECK(why == "output times must increase strictly");
}

TEST_CASE("an output's columns by its name: x at 2k, y beside it, as the run records them") {
  const Model m = mechsynth::multibody::parseLinkage(R"(
units length mm angle deg time s
point O = (0, 0)
point A = (0, -100)
point B = (50, -100)
body arm O A B
revolute O ground arm
drive arm angle = 30 * t
simulate t = 0 .. 1 samples 5
output B A
)", "<two outputs>");
  REQUIRE(m.outputColumn("B"));
  CHECK(*m.outputColumn("B") == 0);
  CHECK(*m.outputColumn("A") == 2);
  CHECK_FALSE(m.outputColumn("O"));     // a point, not an output
  CHECK_FALSE(m.outputColumn("nope"));  // no such point
  const SimulationResult r = Simulator(m, {}).run(m.nominal());
  const int a = *m.outputColumn("A");
  const double turn = 30.0 * std::acos(-1.0) / 180.0;  // the arm turns 30 deg in 1 s
  CHECK(r.points(4, a) == doctest::Approx(100 * std::sin(turn)).epsilon(1e-6));
  CHECK(r.points(4, a + 1) == doctest::Approx(-100 * std::cos(turn)).epsilon(1e-6));
}
