// Singular configurations end a run with a result that says so: time,
// driver angle, cause — never NaN, never an abort.
#include <doctest/doctest.h>

#include <cmath>
#include <random>

#include "mechsynth/multibody/integrator/simulator.hpp"
#include "mechsynth/synth/reference/fourbar_closed_form.hpp"
#include "mechsynth/synth/reference/paper_case.hpp"

using namespace mechsynth;
using namespace mechsynth::multibody;

TEST_CASE("four-bar driven into a dead centre stops at the closed-form toggle angle (1e-9 deg located, 0.1 deg integrated)") {
  const Model model = synth::paperFourBar();
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Simulator sim(model);
  SimulatorOptions sensOpt;
  sensOpt.sensitivities = true;
  Simulator simSens(model, sensOpt);
  SimulatorOptions crawlOpt;  // no fold location: integrate until the measure is 1e-6
  crawlOpt.fold_trigger = 0.0;
  Simulator simCrawl(model, crawlOpt);
  int tested = 0;
  double worst = 0.0, worstCrawl = 0.0;
  while (tested < 30) {
    std::array<double, 6> p{};
    for (int k = 0; k < 6; ++k)
      p[static_cast<size_t>(k)] = synth::kPaperLower[static_cast<size_t>(k)] +
                                  (synth::kPaperUpper[static_cast<size_t>(k)] - synth::kPaperLower[static_cast<size_t>(k)]) * u(rng);
    const double theta0 = std::atan2(p[1], p[0]);
    const auto toggle = synth::FourBarClosedForm::toggleAngle(p);
    // A dead centre strictly inside the 30-degree sweep, with a sound start.
    if (!toggle || *toggle < theta0 + 2 * M_PI / 180 || *toggle > theta0 + 28 * M_PI / 180) continue;
    for (Simulator* s : {&sim, &simSens, &simCrawl}) {
      const SimulationResult r = s->run(p);
      REQUIRE_MESSAGE(r.summary.termination() == Termination::Singular, r.summary.briefReport());
      CHECK(r.summary.reason == StopReason::SingularConfiguration);
      REQUIRE(r.summary.driver_positions.size() == 1);
      CHECK(r.summary.cause.find("singular") != std::string::npos);
      CHECK(r.t.size() < synth::kPaperSamples);
      CHECK(r.points.allFinite());
      CHECK(r.dpoints.all().allFinite());
      const double err = std::abs(r.summary.driver_positions[0] - *toggle) * 180 / M_PI;
      if (s == &simCrawl) {
        worstCrawl = std::max(worstCrawl, err);
        CHECK_MESSAGE(err < 0.1, r.summary.briefReport() << " toggle " << *toggle * 180 / M_PI);
      } else {
        // located as the root of the extended system: exact but for round-off
        worst = std::max(worst, err);
        CHECK_MESSAGE(r.summary.cause.find("located by Newton") != std::string::npos, r.summary.briefReport());
        CHECK_MESSAGE(err < 1e-9, r.summary.briefReport() << " toggle " << *toggle * 180 / M_PI);
      }
    }
    ++tested;
  }
  MESSAGE("30 dead centres: worst |reported - closed-form toggle angle| = " << worst << " deg located, " << worstCrawl
                                                                              << " deg integrating up to them");
}

TEST_CASE("a zero-length link is reported as degenerate, not simulated") {
  const Model model = synth::paperFourBar();
  Simulator sim(model);
  const std::array<double, 6> p{70, 120, 270, 40, 270, 40};  // B0 = O2: zero-length rocker
  const SimulationResult r = sim.run(p);
  CHECK(r.summary.termination() == Termination::Singular);
  CHECK(r.summary.reason == StopReason::DegenerateGeometry);
  CHECK(r.summary.cause.find("coincide") != std::string::npos);
  CHECK(r.t.size() == 0);
}
