// The engine on models of growing size: chains of N parallelogram
// four-bars, where a determinant-based measure had called a well-conditioned
// chain singular (N = 16, 32) or printed nan (N = 64, 128). Every chain
// completes with a measure near 1 and its output on the closed form; a chain
// driven through the parallelograms' flat position stops there.
#include <doctest/doctest.h>

#include <cmath>
#include <string>

#include "mechsynth/multibody/model/linkage_catalogue.hpp"
#include "mechsynth/multibody/format/linkage_format.hpp"
#include "mechsynth/multibody/integrator/simulator.hpp"

using namespace mechsynth::multibody;

TEST_CASE("chains of 1 to 128 parallelogram four-bars complete with a finite measure, on the closed form") {
  for (int n : {1, 3, 8, 16, 32, 64, 128}) {
    INFO("N = " << n);
    const Model model = parseLinkage(parallelogramChain(n), "chain");
    CHECK(model.dof() == 0);
    Simulator sim(model, {});
    const SimulationResult r = sim.run({});
    REQUIRE_MESSAGE(r.summary.ok(), r.summary.cause);
    CHECK(std::isfinite(r.summary.singularity_measure));
    CHECK(r.summary.singularity_measure > 0.5);
    CHECK(r.summary.singularity_measure < 2.0);
    // Every rocker turns with the first: the last coupler's end in closed form.
    const double d = n % 2 == 1 ? 50.0 : 30.0;
    double worst = 0.0;
    for (Eigen::Index k = 0; k < r.t.size(); ++k) {
      const double a = (80.0 + 20.0 * std::sin(2.0 * M_PI * r.t(k))) * M_PI / 180.0;
      worst = std::max(worst, std::hypot(r.points(k, 0) - (100.0 * n + d * std::cos(a)), r.points(k, 1) - d * std::sin(a)));
    }
    CHECK(r.t.size() == 101);
    CHECK(worst < 1e-6);
  }
}

// At the flat position each parallelogram's det Phi_q factor changes sign;
// an odd number of them crossing at once changes the sign of the whole
// (an even number, all at one instant, is a coincidence the sign cannot see).
TEST_CASE("a long chain driven flat stops where det Phi_q changes sign, between two steps") {
  for (int n : {17, 65}) {
    INFO("N = " << n);
    std::string text = parallelogramChain(n);
    // rocker 0 from 80 deg down by 100 deg: every parallelogram lies flat at t = 0.8 s
    const std::string from = "drive rocker0 angle = 20 * sin(360 * t)";
    text.replace(text.find(from), from.size(), "drive rocker0 angle = -100 * t");
    const Model model = parseLinkage(text, "flat chain");
    Simulator sim(model, {});
    const SimulationResult r = sim.run({});
    CHECK(r.summary.termination() == Termination::Singular);
    CHECK(r.summary.reason == StopReason::SingularConfiguration);
    CHECK(r.summary.cause.find("det Phi_q changes sign") != std::string::npos);
    // the step that crosses t = 0.8 s ends the run
    CHECK(r.summary.t_end > 0.8);
    CHECK(r.summary.t_end < 0.9);
    CHECK(r.t.size() > 70);
  }
}
