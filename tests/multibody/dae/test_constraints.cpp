// The kinematic sensitivity residual Phi_q dq/dp + Phi_p, assembled for all
// parameters at once joint by joint (Constraints::sensitivityResidual), is
// the derivative d/de Phi(q + e dq_k, t; p + e e_k) at e = 0: checked against
// central differences of Phi through the geometry, at configurations that
// need not be assembled (the identity holds for any q).
#include <doctest/doctest.h>

#include <random>

#include "mechsynth/multibody/dae/constraints.hpp"
#include "mechsynth/multibody/model/geometry.hpp"
#include "mechsynth/multibody/format/linkage_format.hpp"

using namespace mechsynth;
using namespace mechsynth::multibody;

TEST_CASE("the batched sensitivity residual is Phi_q dq/dp + Phi_p (central differences through the geometry)") {
  // ground pivots, attachments and the driver's offset depend on the parameters
  const Model model = loadLinkage(std::string(MECHSYNTH_SOURCE_DIR) + "/examples/fourbar_paper.linkage");
  const Constraints con(model);
  const int nq = con.nq(), nc = con.nc(), np = model.np();
  std::vector<int> all(static_cast<size_t>(np));
  for (int k = 0; k < np; ++k) all[static_cast<size_t>(k)] = k;
  const std::vector<double> p0 = model.nominal();
  const Geometry g = computeGeometry(model, p0, all);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double worst = 0.0;
  for (int trial = 0; trial < 5; ++trial) {
    std::vector<double> q(static_cast<size_t>(nq)), dq(static_cast<size_t>(nq * np));
    for (int c = 0; c < nq; ++c) q[static_cast<size_t>(c)] = c % 3 == 2 ? 3.0 * u(rng) : 200.0 * u(rng);
    for (double& d : dq) d = u(rng);
    Frames<double> fr;
    con.frames(q.data(), fr);
    std::vector<double> out(static_cast<size_t>(nc * np));
    con.sensitivityResidual(g, q.data(), fr, np, dq.data(), out.data());
    const double t = 0.3, e = 1e-6;
    for (int k = 0; k < np; ++k) {
      auto phiAt = [&](double eps) {
        std::vector<double> p = p0, qe = q, phi(static_cast<size_t>(nc));
        p[static_cast<size_t>(k)] += eps;
        for (int c = 0; c < nq; ++c) qe[static_cast<size_t>(c)] += eps * dq[static_cast<size_t>(c * np + k)];
        const Geometry ge = computeGeometry(model, p, {});
        Frames<double> fe;
        con.frames(qe.data(), fe);
        con.phi(ge.value, qe.data(), fe, t, phi.data());
        return phi;
      };
      const auto plus = phiAt(e), minus = phiAt(-e);
      for (int r = 0; r < nc; ++r) {
        const double fd = (plus[static_cast<size_t>(r)] - minus[static_cast<size_t>(r)]) / (2 * e);
        worst = std::max(worst, std::abs(out[static_cast<size_t>(r * np + k)] - fd) / (1.0 + std::abs(fd)));
      }
    }
  }
  MESSAGE("worst relative difference from central differences: " << worst);
  CHECK(worst < 1e-7);
}
