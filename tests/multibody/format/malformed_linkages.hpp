// Malformed linkage files, each with where the error must point and what it
// must say: shared by the parser tests and the command-line tests.
#pragma once

#include <string>
#include <vector>

#include <doctest/doctest.h>

namespace mechsynth::testing {

inline const std::string kFourBar = R"(units length mm angle deg time s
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

/// A free slider-crank (dynamic analysis): the base of the prismatic, force,
/// initial-rate and physical-value cases.
inline const std::string kFreeSlider = R"(units length mm angle deg time s mass kg
param k = 40 in [5, 100]
point O = (0, 0)
point A = (0, 50)
point B = (150, 0)
point C = (180, 0)
body crank O A mass 0.3 inertia 400
body rod A B mass 0.4 inertia 800
body slider B C mass 0.5 inertia 40
revolute O ground crank
revolute A crank rod
revolute B rod slider
prismatic B ground slider angle 0
spring pull O@ground B@slider stiffness k
simulate t = 0 .. 1 samples 11
output B
)";

inline std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto k = s.find(from);
  REQUIRE(k != std::string::npos);
  return s.replace(k, from.size(), to);
}


struct MalformedCase {
  std::string text, where, what;  ///< where: "f.linkage:L:C:" (the file is named f.linkage)
};

/// Faults of the statements, expressions and model of the reference four-bar.
inline std::vector<MalformedCase> malformedFourBars() {
  const std::string fb = kFourBar;
  return {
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
      {replace(fb, "output B", "output B\nbody loose A B"), "f.linkage:17:6:", "body 'loose' is not connected by any joint"},
      {replace(fb, "output B", "output B\ngravity (0, -981/0)"), "f.linkage:17:9:", "gravity is not a finite vector"},
  };
}

/// Faults of the free slider-crank's slides, forces, rates and physical values.
inline std::vector<MalformedCase> malformedSliders() {
  const std::string fb = kFourBar, sc = kFreeSlider;
  return {
      // prismatic joints and linear drivers
      {replace(sc, "prismatic B ground slider angle 0", "prismatic Q ground slider angle 0"), "f.linkage:13:11:", "unknown point 'Q'"},
      {replace(sc, "prismatic B ground slider angle 0", "prismatic B ground slider along 0"), "f.linkage:13:27:", "expected 'angle' or 'toward'"},
      {replace(sc, "prismatic B ground slider angle 0", "prismatic B ground slider toward Z"), "f.linkage:13:34:", "unknown point 'Z'"},
      {replace(sc, "prismatic B ground slider angle 0", "prismatic B ground slider toward B"), "f.linkage:13:34:", "the axis runs from 'B' toward another point"},
      {replace(sc, "prismatic B ground slider angle 0", "prismatic B ground crank angle 0"), "f.linkage:13:20:", "does not carry point 'B'"},
      {replace(sc, "prismatic B ground slider angle 0", "prismatic B ground slider angle A"), "f.linkage:13:33:", "expected a number for the axis angle"},
      {replace(sc, "output B", "output B\ndrive prismatic Q distance = 10 * t"), "f.linkage:17:17:", "unknown prismatic joint 'Q'"},
      {replace(sc, "output B", "output B\ndrive prismatic B angle = 10 * t"), "f.linkage:17:19:", "expected 'distance'"},
      {replace(sc, "output B", "output B\ndrive prismatic B distance = k * t"), "f.linkage:17:30:", "parameter 'k' cannot appear here"},
      // point forces
      {replace(sc, "output B", "output B\nforce push C@slider (-10, 0)\nforce push B@slider (1, 0)"), "f.linkage:18:1:", "duplicate name 'push'"},
      {replace(sc, "output B", "output B\nforce push C@ground (-10, 0)"), "f.linkage:17:14:", "a force acts on a moving body"},
      {replace(sc, "output B", "output B\nforce push A@slider (-10, 0)"), "f.linkage:17:12:", "does not carry point 'A'"},
      {replace(sc, "output B", "output B\nforce push C@slider 10"), "f.linkage:17:21:", "expected a point (x, y) for the force"},
      {replace(sc, "output B", "output B\nforce push C@slider (-10, 0) in wind"), "f.linkage:17:33:", "expected 'world' or 'body'"},
      {replace(sc, "output B", "output B\nforce push C@slider (-10 * t, 0)"), "f.linkage:17:28:", "'t' (time) may only appear in a drive law"},
      {replace(sc, "output B", "output B\nforce push C@slider (B.x, 0)"), "f.linkage:17:22:", "point 'B' cannot appear here"},
      // initial rates
      {replace(sc, "output B", "output B\ninitial crunk rate = 10"), "f.linkage:17:9:", "unknown body 'crunk'"},
      {replace(sc, "output B", "output B\ninitial revolute Q rate = 10"), "f.linkage:17:18:", "unknown revolute 'Q'"},
      {replace(sc, "output B", "output B\ninitial crank speed = 10"), "f.linkage:17:15:", "expected 'rate'"},
      {replace(sc, "output B", "output B\ninitial crank rate = 10\ninitial crank rate = 20"), "f.linkage:18:9:", "a second initial rate of crank"},
      {replace(sc, "output B", "output B\ninitial crank rate = 10\ninitial rod rate = 20"), "f.linkage:18:9:", "fixed by the constraints or the rates before it"},
      {replace(sc, "output B", "output B\ninitial ground rate = 10"), "f.linkage:17:9:", "ground has no rate"},
      {replace(fb, "output B", "output B\ninitial crank rate = 10"), "f.linkage:17:9:", "initial rates need a dynamic analysis"},
      // physical values
      {replace(sc, "param k = 40 in [5, 100]", "param k = -4 in [-5, 100]"), "f.linkage:14:8:", "must not be negative"},
      {replace(sc, "mass 0.3 inertia 400", "mass k - 50 inertia 400"), "f.linkage:7:6:", "must be positive"},
      {replace(sc, "mass 0.3 inertia 400", "mass A inertia 400"), "f.linkage:7:21:", "point 'A' cannot appear here"},
      {replace(sc, "stiffness k", "stiffness k * t"), "f.linkage:14:45:", "'t' (time) may only appear in a drive law"},
  };
}

/// Every malformed file, each with where and what its error says.
inline std::vector<MalformedCase> malformedLinkages() {
  std::vector<MalformedCase> all = malformedFourBars();
  for (auto& c : malformedSliders()) all.push_back(std::move(c));
  return all;
}

}  // namespace mechsynth::testing
