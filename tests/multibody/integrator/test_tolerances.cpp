// Default tolerances do not depend on the length unit: the same mechanism in
// millimetres and in metres is integrated equally accurately; explicit tight
// tolerances leave the multipliers (and their sensitivities) alone.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "mechsynth/multibody/format/linkage_format.hpp"
#include "mechsynth/multibody/integrator/simulator.hpp"

using namespace mechsynth::multibody;

namespace {

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

// A double pendulum (two bars, 120 and 90 mm) released from rest, its
// lengths written in the unit `unit` [m per file unit: 1e-3 or 1].
std::string doublePendulum(double unit) {
  auto len = [&](double mm) { return num(mm * 1e-3 / unit); };
  auto inertia = [&](double m, double mm) { return num(m * std::pow(mm * 1e-3 / unit, 2) / 12.0); };
  return "units length " + std::string(unit == 1.0 ? "m" : "mm") + "  angle deg  time s  mass kg\n" +
         "param l1 = " + len(120) + " in [" + len(100) + ", " + len(140) + "]\n" +
         "point O = (0, 0)\npoint A = polar(l1, -30)\npoint B = A + polar(" + len(90) + ", 10)\n" +
         "body upper O A mass 1 inertia " + inertia(1, 120) + "\nbody lower A B mass 0.5 inertia " +
         inertia(0.5, 90) + "\nrevolute O ground upper\nrevolute A upper lower\ngravity (0, " +
         num(-9.81 / unit) + ")\nsimulate t = 0 .. 1  samples 101\noutput B\n";
}

// The four-bar of the paper at its nominal set, in the unit `unit`.
std::string fourBar(double unit) {
  auto len = [&](double mm) { return num(mm * 1e-3 / unit); };
  return "units length " + std::string(unit == 1.0 ? "m" : "mm") + "  angle deg  time s\n" + "point O1 = (0, 0)\n" +
         "point O2 = (" + len(200) + ", " + len(40) + ")\npoint A = (" + len(70) + ", " + len(120) + ")\n" +
         "point B = (" + len(280) + ", " + len(120) + ")\npoint E = (A + B) / 2\n" +
         "body crank O1 A\nbody coupler A B E\nbody rocker O2 B\nrevolute O1 ground crank\n"
         "revolute A crank coupler\nrevolute B coupler rocker\nrevolute O2 rocker ground\n"
         "drive crank angle = 30 * t\nsimulate t = 0 .. 1  samples 200\noutput E\n";
}

// Max |phi - phi_ref| over the run, the bodies' angles [rad], at the default
// tolerances against rtol 1e-12.
double angleError(const Model& m) {
  SimulatorOptions o;
  const SimulationResult r = Simulator(m, o).run(m.nominal());
  o.rtol = 1e-12;
  const SimulationResult ref = Simulator(m, o).run(m.nominal());
  REQUIRE(r.summary.ok());
  REQUIRE(ref.summary.ok());
  double e = 0.0;
  for (int c = 2; c < m.nq(); c += 3) e = std::max(e, (r.q.col(c) - ref.q.col(c)).cwiseAbs().maxCoeff());
  return e;
}

}  // namespace

TEST_CASE("the same mechanism in mm and in m: the same angle error at the default tolerances (within 2x)") {
  for (const bool dynamic : {true, false}) {
    const Model mm = parseLinkage(dynamic ? doublePendulum(1e-3) : fourBar(1e-3));
    const Model m = parseLinkage(dynamic ? doublePendulum(1.0) : fourBar(1.0));
    CHECK(m.lengthScale() == doctest::Approx(mm.lengthScale() * 1e-3).epsilon(1e-9));
    const double emm = angleError(mm), em = angleError(m);
    MESSAGE(std::string(dynamic ? "double pendulum" : "four-bar") << ": angle error " << emm << " rad in mm, " << em
                                                       << " rad in m");
    CHECK(em < 2.0 * emm);
    CHECK(emm < 2.0 * em);
    CHECK(emm < (dynamic ? 1e-6 : 1e-7));
  }
}

TEST_CASE("tight explicit tolerances (rtol = atol = 1e-11, metres) keep a dynamic run with sensitivities working") {
  const Model m = parseLinkage(doublePendulum(1.0));
  SimulatorOptions o;
  o.rtol = o.atol = 1e-11;
  o.sensitivities = true;
  const SimulationResult r = Simulator(m, o).run(m.nominal());
  CHECK_MESSAGE(r.summary.ok(), r.summary.briefReport());
  CHECK(r.summary.rtol == 1e-11);
  CHECK(r.summary.atol_length == 1e-11);
  CHECK(r.summary.atol_angle == doctest::Approx(1e-11 / m.lengthScale()));
}

TEST_CASE("atol defaults to rtol times the model's size, an explicit one is taken as given") {
  const Model m = parseLinkage(fourBar(1e-3));
  SimulatorOptions o;
  o.rtol = 1e-10;
  const auto r = Simulator(m, o).run(m.nominal());
  CHECK(r.summary.atol_length == doctest::Approx(1e-10 * m.lengthScale()));
  CHECK(r.summary.atol_angle == doctest::Approx(1e-10));
  o.atol = 1e-9;
  const auto e = Simulator(m, o).run(m.nominal());
  CHECK(e.summary.rtol == 1e-10);
  CHECK(e.summary.atol_length == 1e-9);
  const auto d = Simulator(m, SimulatorOptions{}).run(m.nominal());
  CHECK(d.summary.rtol == SimulatorOptions::defaultTolerance(Analysis::Kinematic));
  CHECK(d.summary.atol_length == doctest::Approx(d.summary.rtol * m.lengthScale()));
}
