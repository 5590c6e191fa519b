// Non-finite input anywhere gives a clear outcome, never a crash or NaN
// results: a NaN or infinite parameter set is a failed run with its cause.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>

#include "mechsynth/multibody/format/linkage_format.hpp"
#include "mechsynth/multibody/integrator/simulator.hpp"

using namespace mechsynth::multibody;

TEST_CASE("a NaN or infinite parameter is a failed run naming it, with or without sensitivities") {
  for (const char* name : {"fourbar_paper", "pendulum"}) {
    const Model m = loadLinkage(std::string(MECHSYNTH_SOURCE_DIR) + "/examples/" + name + ".linkage");
    for (const double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                             -std::numeric_limits<double>::infinity()}) {
      for (const bool sens : {false, true}) {
        std::vector<double> p = m.nominal();
        p[0] = bad;
        SimulatorOptions o;
        o.sensitivities = sens;
        const SimulationResult r = Simulator(m, o).run(p);
        INFO(std::string(name) << ", p0 = " << bad << ", sensitivities " << sens << ": " << r.summary.briefReport());
        CHECK(r.summary.termination() == Termination::Failure);
        CHECK(r.summary.cause.find(m.parameters()[0].name) != std::string::npos);
        CHECK(r.points.allFinite());
      }
    }
  }
}
