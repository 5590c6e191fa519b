// The paper's four-bar as synth builds it in C++ against the reference
// linkage file examples/fourbar_paper.linkage.
#include <doctest/doctest.h>

#include <random>

#include "mechsynth/multibody/format/linkage_format.hpp"
#include "mechsynth/multibody/integrator/simulator.hpp"
#include "mechsynth/synth/reference/paper_case.hpp"

using namespace mechsynth;
using namespace mechsynth::multibody;

TEST_CASE("the reference linkage file gives the same trajectories as the model built in C++") {
  const Model file = loadLinkage(std::string(MECHSYNTH_SOURCE_DIR) + "/examples/fourbar_paper.linkage");
  const Model code = synth::paperFourBar();
  REQUIRE(file.parameterNames() == code.parameterNames());
  CHECK(file.dof() == 0);
  SimulatorOptions o;
  o.sensitivities = true;
  o.rtol = 1e-10;  // runs that step differently (and whose nominal sizes differ) still agree to 1e-8
  o.atol = 1e-10 * 110.0;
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
