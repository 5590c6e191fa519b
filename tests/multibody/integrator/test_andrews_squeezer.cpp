// Andrews' squeezing mechanism (examples/andrews_squeezer.linkage) against
// the test set's reference at t = 0.03 s (PSIDE, tolerances 1e-14): the
// seven angles, the relative ones from the bodies' absolute rotations.
#include <doctest/doctest.h>

#include <array>
#include <cmath>
#include <string>

#include "mechsynth/multibody/format/linkage_format.hpp"
#include "mechsynth/multibody/integrator/simulator.hpp"

using namespace mechsynth::multibody;

namespace {

// beta, Theta, gamma, Phi, delta, Omega, epsilon at t = 0.03 s (the CWI/Bari test set's andrews).
constexpr std::array<double, 7> kReference = {0.1581077119629904e+2,  -0.1575637105984298e+2, 0.4082224013073101e-1,
                                              -0.5347301163226948e+0, 0.5244099658805304e+0,  0.5347301163226948e+0,
                                              0.1048080741042263e+1};

double worstAngleError(double rtol, double atol) {
  const Model m = loadLinkage(std::string(MECHSYNTH_SOURCE_DIR) + "/examples/andrews_squeezer.linkage");
  SimulatorOptions o;
  o.rtol = rtol, o.atol = atol;
  Simulator sim(m, o);
  const std::vector<double> p = m.nominal();  // the initial angles, in the file's parameter order
  const SimulationResult r = sim.run(p);
  REQUIRE(r.summary.ok());
  const Eigen::Index last = r.t.size() - 1;
  REQUIRE(r.t(last) == doctest::Approx(0.03));
  std::array<double, 7> d{};  // each body's rotation since t = 0
  for (int k = 0; k < 7; ++k) d[static_cast<size_t>(k)] = r.q(last, 3 * k + 2) - r.q(0, 3 * k + 2);
  const std::array<double, 7> got = {p[0] + d[0], p[1] + d[1] - d[0], p[2] + d[2], p[3] + d[3] - d[4],
                                     p[4] + d[4], p[5] + d[5] - d[6], p[6] + d[6]};
  double worst = 0.0;
  for (size_t k = 0; k < 7; ++k) worst = std::max(worst, std::abs(got[k] - kReference[k]));
  return worst;
}

}  // namespace

TEST_CASE("Andrews' squeezer at t = 0.03 s: the seven angles within 6e-9 rad at rtol 1e-10, atol 1e-14") {
  // Measured: 3.39e-9 rad (beta and Theta; the others within 5e-11); at the
  // default tolerances 6.5e-7, at rtol 1e-11 and atol 1e-15 1.25e-9.
  CHECK(worstAngleError(1e-10, 1e-14) < 6e-9);
  CHECK(worstAngleError(0.0, 0.0) < 2e-6);
}
