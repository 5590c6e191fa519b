// The linkage text format: the reference file against the C++-built model,
// write -> read round trips, any order, and malformed files that each give a
// file:line:col message naming the problem.
#include <doctest/doctest.h>

#include <random>

#include "multibody/linkage_format.hpp"
#include "multibody/simulator.hpp"
#include "synth/paper_case.hpp"

using namespace mechsynth;
using namespace mechsynth::multibody;

namespace {

const std::string kFourBar = R"(units length mm angle deg time s
param xA = 40 in [0, 140]
point O1 = (0, 0)
point O2 = (200, 40)
point A = (xA, 120)
point B = (280, 120)
body crank O1 A
body coupler A B
body rocker O2 B
revolute O1 ground crank
revolute A crank coupler
revolute B coupler rocker
revolute O2 rocker ground
drive crank angle = 30 * t
simulate t = 0 .. 1 samples 11
output B
)";

std::string errorOf(const std::string& text) {
  try {
    parseLinkage(text, "f.linkage");
  } catch (const LinkageError& e) {
    return e.what();
  }
  return "(no error)";
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto k = s.find(from);
  REQUIRE(k != std::string::npos);
  return s.replace(k, from.size(), to);
}

}  // namespace

TEST_CASE("the reference linkage file gives the same trajectories as the model built in C++") {
  const Model file = loadLinkage(std::string(MECHSYNTH_SOURCE_DIR) + "/examples/fourbar_paper.linkage");
  const Model code = synth::paperFourBar();
  REQUIRE(file.parameterNames() == code.parameterNames());
  CHECK(file.dof() == 0);
  SimulatorOptions o;
  o.sensitivities = true;
  Simulator a(file, o), b(code, o);
  std::mt19937_64 rng(4);
  for (const auto& p : synth::sampleValidPaperSets(rng, 5)) {
    const auto ra = a.run(p), rb = b.run(p);
    REQUIRE(ra.summary.ok());
    // the laws 30 deg/s * t and pi/6 rad/s * t differ in the last bit: IDAS may step differently
    CHECK((ra.points - rb.points).cwiseAbs().maxCoeff() < 1e-8);
    CHECK((ra.dpoints[2] - rb.dpoints[2]).cwiseAbs().maxCoeff() < 1e-8);
  }
}

TEST_CASE("write then read gives the same model") {
  const Model m = parseLinkage(kFourBar);
  const std::string text = writeLinkage(m);
  const Model back = parseLinkage(text, "written");
  CHECK(back.parameterNames() == m.parameterNames());
  CHECK(back.bodies().size() == m.bodies().size());
  CHECK(back.joints().size() == m.joints().size());
  CHECK(writeLinkage(back) == text);  // a fixed point
  Simulator a(m), b(back);
  const auto ra = a.run(m.nominal()), rb = b.run(back.nominal());
  REQUIRE(ra.summary.ok());
  CHECK((ra.points - rb.points).cwiseAbs().maxCoeff() < 1e-12);
  // with other parameter values written as the nominal ones
  const std::vector<double> p{60.0};
  const Model moved = parseLinkage(writeLinkage(m, p));
  CHECK(moved.nominal()[0] == 60.0);
}

TEST_CASE("statements may come in any order; points may use points defined later") {
  const std::string shuffled = R"(output B
drive crank angle = 30 * t
revolute O2 rocker ground
body rocker O2 B
point B = A + (240, 0)      # B defined from A, which comes later
body crank O1 A
revolute O1 ground crank
point A = (xA, 120)
body coupler A B
revolute A crank coupler
revolute B coupler rocker
point O1 = (0, 0)
point O2 = (200, 40)
param xA = 40 in [0, 140]
)";
  const Model m = parseLinkage(shuffled);
  Simulator s(m);
  const auto r = s.run(m.nominal());
  REQUIRE(r.summary.ok());
  CHECK(r.points(0, 0) == doctest::Approx(280.0));
}

TEST_CASE("drive laws are expressions of t with exact derivatives; degrees are converted") {
  const Model m = parseLinkage(replace(kFourBar, "drive crank angle = 30 * t", "drive crank angle = 20 * sin(90 * t)"));
  const MotionLaw& law = m.drivers()[0].law;
  const double d2r = M_PI / 180, t = 0.3;
  CHECK(law.derivative(0, t) == doctest::Approx(20 * d2r * std::sin(90 * d2r * t)).epsilon(1e-14));
  CHECK(law.derivative(1, t) == doctest::Approx(20 * d2r * 90 * d2r * std::cos(90 * d2r * t)).epsilon(1e-14));
  CHECK(law.derivative(2, t) == doctest::Approx(-20 * d2r * std::pow(90 * d2r, 2) * std::sin(90 * d2r * t)).epsilon(1e-14));
}

TEST_CASE("intersect() builds a point from two distances") {
  const Model m = parseLinkage(replace(kFourBar, "point B = (280, 120)", "point B = intersect(A, 240, O2, 113.13708498984761, 1)"));
  const std::vector<double> p = m.nominal();
  const PointExpr& B = m.points()[3].p0;
  CHECK(B.x.eval<double>(std::span<const double>(p)) == doctest::Approx(280.0).epsilon(1e-12));
  CHECK(B.y.eval<double>(std::span<const double>(p)) == doctest::Approx(120.0).epsilon(1e-12));
}

TEST_CASE("malformed files: file:line:col and the problem, never a crash") {
  struct Case {
    std::string text, where, what;
  };
  const std::string fb = kFourBar;
  const std::vector<Case> cases = {
      {"prm x = 1 in [0, 2]\n", "f.linkage:1:1:", "unknown statement 'prm'; did you mean 'param'?"},
      {"param x = 5 in [0, 2]\n", "f.linkage:1:7:", "outside its range"},
      {"param x = 1 in [3, 2]\n", "f.linkage:1:17:", "empty range"},
      {"param x = 1 [0, 2]\n", "f.linkage:1:13:", "expected 'in [lower, upper]'"},
      {replace(fb, "point A = (xA, 120)", "point A = (xQ, 120)"), "f.linkage:5:12:", "unknown name 'xQ'"},
      {replace(fb, "point A = (xA, 120)", "point A = (xa, 120)"), "f.linkage:5:12:", "did you mean 'xA'?"},
      {replace(fb, "point B = (280, 120)", "point A = (280, 120)"), "f.linkage:6:7:", "duplicate name 'A' (first defined at line 5)"},
      {replace(fb, "param xA", "param O1"), "f.linkage:3:7:", "duplicate name 'O1'"},
      {replace(fb, "body crank O1 A", "body crank O1"), "f.linkage:7:6:", "it needs at least two"},
      {replace(fb, "body crank O1 A", "body crank O1 Q"), "f.linkage:7:15:", "unknown point 'Q'"},
      {replace(fb, "revolute O1 ground crank", "revolute O1 ground crnk"), "f.linkage:10:20:", "unknown body 'crnk'; did you mean 'crank'?"},
      {replace(fb, "revolute O1 ground crank", "revolute O1 ground rocker"), "f.linkage:10:20:", "does not carry point 'O1'"},
      {replace(fb, "revolute A crank coupler", "revolute A crank crank"), "f.linkage:11:18:", "two different bodies"},
      {replace(fb, "drive crank angle", "drive crunk angle"), "f.linkage:14:7:", "unknown body 'crunk'"},
      {replace(fb, "30 * t", "xA * t"), "f.linkage:14:21:", "parameter 'xA' cannot appear here"},
      {replace(fb, "30 * t", "A * t"), "f.linkage:14:21:", "point 'A' cannot appear here"},
      {replace(fb, "point O2 = (200, 40)", "point O2 = (200, t)"), "f.linkage:4:18:", "'t' (time) may only appear in a drive law"},
      {replace(fb, "point B = (280, 120)", "point B = E\npoint E = B"), "f.linkage:", "is defined in terms of itself"},
      {replace(fb, "point B = (280, 120)", "point B = 280"), "f.linkage:6:11:", "expected a point (x, y)"},
      {replace(fb, "point B = (280, 120)", "point B = A + 1"), "f.linkage:6:13:", "cannot add a point and a number"},
      {replace(fb, "point B = (280, 120)", "point B = A * A"), "f.linkage:6:13:", "cannot multiply two points"},
      {replace(fb, "point B = (280, 120)", "point B = (sine(1), 0)"), "f.linkage:6:12:", "unknown function 'sine'; did you mean 'sin'?"},
      {replace(fb, "point B = (280, 120)", "point B = (atan2(1), 0)"), "f.linkage:6:12:", "'atan2' takes 2 argument(s), given 1"},
      {replace(fb, "point B = (280, 120)", "point B = (280; 120)"), "f.linkage:6:15:", "unexpected character ';'"},
      {replace(fb, "point B = (280, 120)", "point B = (280, 120"), "f.linkage:6:20:", "expected ')', found the end of the line"},
      {replace(fb, "point B = (280, 120)", "point B = (280, 120) 5"), "f.linkage:6:22:", "unexpected '5' at the end"},
      {replace(fb, "samples 11", "samples 1.5"), "f.linkage:15:29:", "samples must be a whole number"},
      {replace(fb, "t = 0 .. 1", "t = 1 .. 0"), "f.linkage:15:19:", "end time must be after the start time"},
      {replace(fb, "drive crank angle = 30 * t\n", ""), "f.linkage:7:6:", "needs a mass and inertia"},
      {replace(fb, "drive crank angle = 30 * t", "drive crank angle = 30 * t\ndrive crank angle = 10 * t"), "f.linkage:15:1:", "duplicate name 'crank'"},
      {replace(fb, "drive crank angle = 30 * t", "drive crank angle = 30 * t\ndrive rocker angle = 10 * t"), "f.linkage:15:7:", "redundant or conflicting constraints: driver 'rocker'"},
      {replace(fb, "output B", "output Z"), "f.linkage:16:8:", "unknown point 'Z'"},
      {replace(fb, "output B", "point F = (1, 1)\noutput F"), "f.linkage:16:7:", "is not on a moving body"},
      {replace(fb, "angle deg", "angle grad"), "f.linkage:1:23:", "angle unit must be deg or rad"},
      {replace(fb, "body crank O1 A", "body crank O1 A mass 1"), "f.linkage:7:17:", "give both mass and inertia"},
      {replace(fb, "point B = (280, 120)", "point B = " + std::string(400, '(') + "1" + std::string(400, ')')), "f.linkage:6:", "nested too deeply"},
      {"", "f.linkage:1:1:", "the file defines no body"},
      {"# only a comment\n\n", "f.linkage:1:1:", "the file defines no body"},
      {replace(fb, "point B = (280, 120)", "point B = (1e999, 120)"), "f.linkage:6:12:", "out of range"},
      {replace(fb, "point B = (280, 120)", "point B = intersect(A, 1, O2, 1, 1)"), "f.linkage:6:7:", "has no real value"},
      {replace(fb, "body crank O1 A", "body ground O1 A"), "f.linkage:7:6:", "'ground' is a reserved name"},
      {replace(fb, "simulate t = 0 .. 1 samples 11", "simulate t = 0 .. 1 samples 11\nsimulate t = 0 .. 2 samples 11"), "f.linkage:16:10:", "a second 'simulate'"},
      {"point\n", "f.linkage:1:1:", "expected a name after 'point'"},
      {std::string("point A = (0, 0)\x01\n"), "f.linkage:1:17:", "unexpected byte 1"},
  };
  CHECK(cases.size() >= 30);
  for (const auto& c : cases) {
    const std::string e = errorOf(c.text);
    CHECK_MESSAGE(e.rfind(c.where, 0) == 0, "expected at " << c.where << ", got: " << e);
    CHECK_MESSAGE(e.find(c.what) != std::string::npos, "expected '" << c.what << "', got: " << e);
  }
}

TEST_CASE("a missing file is a clear error") {
  CHECK_THROWS_WITH_AS(loadLinkage("/nonexistent/x.linkage"), "/nonexistent/x.linkage:0:0: cannot read the file",
                       LinkageError);
}

TEST_CASE("every example: write -> read is a fixed point and simulates the same") {
  for (const char* name : {"fourbar_paper", "pendulum", "double_pendulum", "fourbar_gravity", "crank_rocker_spring",
                           "watt_sixbar", "stephenson_sixbar", "jansen_leg", "peaucellier", "chebyshev_lambda"}) {
    const Model m = loadLinkage(std::string(MECHSYNTH_SOURCE_DIR) + "/examples/" + name + ".linkage");
    const std::string text = writeLinkage(m);
    CHECK_MESSAGE(text.size() < 20000, name << " writes " << text.size() << " bytes");
    const Model back = parseLinkage(text, name);
    CHECK(writeLinkage(back) == text);
    SimulatorOptions o;
    o.times = {0.0, 0.1, 0.2};
    Simulator a(m, o), b(back, o);
    const auto ra = a.run(m.nominal()), rb = b.run(back.nominal());
    REQUIRE_MESSAGE(ra.summary.ok(), name);
    REQUIRE(rb.summary.ok());
    CHECK_MESSAGE((ra.q - rb.q).cwiseAbs().maxCoeff() < 1e-9, name);
  }
}
