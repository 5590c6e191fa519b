// The gear pair: its blocks against central differences (gears on ground
// and a planetary train whose carrier turns, several ratios), its row's
// name, the builder's refusals and its statement read, written and read
// back; the geared five-bar example against its closed form.
#include "element_checks.hpp"

#include <cmath>

#include "mechsynth/multibody/builder/model_builder.hpp"
#include "mechsynth/multibody/elements/gear_pair.hpp"
#include "mechsynth/multibody/integrator/simulator.hpp"
#include "../integrator/closed_form_check.hpp"

using namespace mechsynth;
using namespace mechsynth::multibody;

namespace {

// Two gears: on ground pivots (`planetary` false), or a planet on a turning
// arm meshing with a fixed sun (the sun is ground). Seeded positions, a
// parameter in every pivot, the ratio given.
Model gearTrain(bool planetary, double ratio, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  ModelBuilder b;
  const Expr ax = b.addParameter("ax", 10 * u(rng), -20, 20), cx = b.addParameter("cx", 60 + 10 * u(rng), 40, 80);
  const Expr th = b.addParameter("th", 0.5 + 0.3 * u(rng), -1, 2);
  const PointIndex O = b.addPoint("O", {ax, 0.0});
  const PointIndex C = b.addPoint("C", {cx, 5 * u(rng)});
  const PointIndex E = b.addPoint("E", PointExpr{cx + 20 * cos(th), 20 * sin(th)});
  if (planetary) {
    const BodyIndex arm = b.addBody("arm", {O, C});
    const BodyIndex planet = b.addBody("planet", {C, E});
    b.addRevolute("O", O, kGround, arm);
    b.addRevolute("C", C, arm, planet);
    b.addJoint(GearPair{"mesh", kGround, planet, arm, ratio});
    b.addBodyAngleDriver("turn", arm, MotionLaw::harmonic(0.4, 3.0, 0.2));
  } else {
    const PointIndex D = b.addPoint("D", {ax + 15.0, 10 * u(rng)});
    const BodyIndex first = b.addBody("first", {O, D});
    const BodyIndex second = b.addBody("second", {C, E});
    b.addRevolute("O", O, kGround, first);
    b.addRevolute("C", C, kGround, second);
    b.addJoint(GearPair{"mesh", first, second, kGround, ratio});
    b.addBodyAngleDriver("turn", first, MotionLaw::polynomial({0.0, 2.0, -0.5}));
  }
  b.addOutput(E);
  return b.build();
}

}  // namespace

TEST_CASE("gear pair: every block against central differences, on ground pivots and on a turning carrier") {
  for (std::uint64_t seed = 1; seed <= 6; ++seed)
    for (bool planetary : {false, true}) {
      const double ratio = std::array<double, 3>{-1.0, -2.5, 1.5}[seed % 3];
      CAPTURE(seed);
      CAPTURE(planetary);
      const Model m = gearTrain(planetary, ratio, seed);
      CHECK(m.dof() == 0);  // 6 coordinates: 2 revolutes, the gear, the driver
      REQUIRE(m.joints<GearPair>().size() == 1);
      const int row = m.jointRow(GearIndex(0));
      CHECK(m.constraintName(row) == "gear 'mesh' (angles)");
      CHECK(m.constraintSubject(row) == "gear:mesh");
      const GearConstraint gear(m, m.joints<GearPair>()[0], 0, row);
      std::mt19937_64 rng(seed);
      CHECK(test::elementWorstError(m, gear, rng, 0.4) < 1e-7);
      // the planet turns ratio times the arm's turn relative to the arm, so
      // (1 - ratio) times it absolutely: q_planet - q_planet(0) = (1 - R)(q_arm - q_arm(0))
      Simulator sim(m);
      const auto run = sim.run(m.nominal());
      REQUIRE(run.summary.ok());
      const int a = 0, b = 1;  // moving bodies: (arm, planet) or (first, second)
      const double slope = planetary ? 1.0 - ratio : ratio;
      double worst = 0.0;
      for (Eigen::Index k = 0; k < run.t.size(); ++k)
        worst = std::max(worst, std::abs((run.q(k, 3 * b + 2) - run.q(0, 3 * b + 2)) -
                                         slope * (run.q(k, 3 * a + 2) - run.q(0, 3 * a + 2))));
      CHECK(worst < 1e-9);
    }
}

TEST_CASE("gear pair: the builder refuses a gear on itself, on its own carrier, a zero ratio") {
  ModelBuilder b;
  const PointIndex O = b.addPoint("O", {0.0, 0.0}), A = b.addPoint("A", {10.0, 0.0});
  const PointIndex C = b.addPoint("C", {30.0, 0.0});
  const BodyIndex crank = b.addBody("crank", {O, A}), arm = b.addBody("arm", {A, C});
  auto refusal = [&](GearPair g) {
    try {
      ModelBuilder copy = b;
      copy.addJoint(std::move(g));
    } catch (const ModelError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  CHECK(refusal({"g", crank, crank}) == "gear 'g' turns body 'crank' against itself");
  CHECK(refusal({"g", crank, kGround, crank}) == "gear 'g': the carrier must be neither of the two gears");
  CHECK(refusal({"g", crank, arm, kGround, 0.0}) == "gear 'g': the ratio must be a finite number other than 0");
  CHECK(refusal({"g", crank, BodyIndex(7)}) == "gear 'g': unknown body");
}

TEST_CASE("gear statement: read, written and read back, its faults at file:line:col") {
  const std::string path = MECHSYNTH_SOURCE_DIR "/examples/geared_fivebar.linkage";
  const Model m = loadLinkage(path);
  REQUIRE(m.joints<GearPair>().size() == 1);
  CHECK(m.joints<GearPair>()[0].ratio == -1.0);
  const std::string text = writeLinkage(m);
  CHECK(text.find("gear mesh crank1 crank2 ratio -1\n") != std::string::npos);
  const Model back = parseLinkage(text, "written");
  CHECK(writeLinkage(back) == text);
  auto error = [](const std::string& gear) {
    const std::string file = "point O = (0, 0)\npoint A = (10, 0)\npoint B = (30, 0)\npoint C = (40, 0)\n"
                             "body one O A\nbody two B C\nrevolute O ground one\nrevolute B ground two\n" +
                             gear + "\ndrive one angle = 90 * t\n";
    try {
      parseLinkage(file, "g.linkage");
    } catch (const LinkageError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  CHECK(error("gear g one two ratio -2 carrier ground").empty());
  CHECK(error("gear g one two -2") == "g.linkage:9:16: expected 'ratio', found '-'");
  CHECK(error("gear g one two rate -2") == "g.linkage:9:16: expected 'ratio' after the two bodies, found 'rate'");
  CHECK(error("gear g one too ratio -2").rfind("g.linkage:9:12: unknown body 'too'; did you mean 'two'?", 0) == 0);
  CHECK(error("gear g one two ratio r") .rfind("g.linkage:9:", 0) == 0);
  CHECK(error("gear g one one ratio -2") == "g.linkage:9:1: gear 'g' turns body 'one' against itself");
}

TEST_CASE("geared five-bar example: the second crank turns -1 times the first, P against the closed form") {
  const Model m = loadLinkage(MECHSYNTH_SOURCE_DIR "/examples/geared_fivebar.linkage");
  // P = intersect(A, l3, B, l4, -1), A = polar(r1, 90 + 360 t), B = O2 + polar(r2, ph - 360 t)
  const testing::ClosedForm closed = [](const std::vector<double>& p, const Eigen::VectorXd& t) {
    const double d = p[0], r1 = p[1], r2 = p[2], l3 = p[3], l4 = p[4], ph = p[5], deg = M_PI / 180;
    Eigen::MatrixXd P(t.size(), 2);
    for (Eigen::Index k = 0; k < t.size(); ++k) {
      const Eigen::Vector2d A = r1 * Eigen::Vector2d(std::cos((90 + 360 * t(k)) * deg), std::sin((90 + 360 * t(k)) * deg));
      const Eigen::Vector2d B = Eigen::Vector2d(d, 0) + r2 * Eigen::Vector2d(std::cos((ph - 360 * t(k)) * deg),
                                                                             std::sin((ph - 360 * t(k)) * deg));
      const Eigen::Vector2d D = B - A, u = D.normalized(), n(-u.y(), u.x());
      const double L = D.norm(), x = (l3 * l3 - l4 * l4 + L * L) / (2 * L);
      P.row(k) = (A + x * u - std::sqrt(l3 * l3 - x * x) * n).transpose();
    }
    return P;
  };
  MESSAGE("geared five-bar: worst position error " << testing::checkAgainstClosedForm(m, closed, 10, 29) << " mm");
}
