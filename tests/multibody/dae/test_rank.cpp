// The rank analysis of Phi_q: the sparse QR (large groups) against the dense
// row-by-row one (small groups) on random linkages of every family, on
// chains of parallelograms, at a flat instant where rows become dependent,
// and with a redundant crank; the rows it keeps are independent.
#include <doctest/doctest.h>

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "mechsynth/multibody/dae/constraints.hpp"
#include "mechsynth/multibody/dae/dof.hpp"
#include "mechsynth/multibody/format/linkage_format.hpp"
#include "mechsynth/multibody/model/geometry.hpp"
#include "mechsynth/multibody/model/linkage_catalogue.hpp"
#include "multibody/random_linkages.hpp"

using namespace mechsynth::multibody;

namespace {

// The dense and the sparse analysis of every row of m at q (q0 if empty):
// the same rank and count of redundant rows, and the rows each keeps of
// full rank (a dense rank-revealing QR of them).
void checkSparseAgainstDense(const Model& m, Eigen::VectorXd q = {}) {
  const Constraints all = Constraints::allRows(m);
  GeometryT<double> g = evaluateGeometry<double>(m, std::span<const double>(m.nominal()));
  if (q.size()) g.q0 = q;
  const DofReport dense = analyseDof(all, g, 1e-9, 1 << 30);
  const DofReport sparse = analyseDof(all, g, 1e-9, 0);
  CHECK(sparse.rank == dense.rank);
  CHECK(sparse.redundant.size() == dense.redundant.size());
  const Eigen::MatrixXd J = constraintJacobian(all, g, g.q0.data());
  for (const DofReport* rep : {&dense, &sparse}) {
    std::vector<char> dropped(static_cast<size_t>(m.nc()), 0);
    for (int r : rep->redundant) dropped[static_cast<size_t>(r)] = 1;
    Eigen::MatrixXd kept(m.nc() - static_cast<int>(rep->redundant.size()), m.nq());
    for (int r = 0, k = 0; r < m.nc(); ++r)
      if (!dropped[static_cast<size_t>(r)]) kept.row(k++) = J.row(r);
    Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(kept.transpose());
    qr.setThreshold(1e-9);
    CHECK(qr.rank() == kept.rows());
  }
}

}  // namespace

TEST_CASE("rank by sparse QR: the dense analysis's rank and redundant count on random linkages of every family") {
  int checked = 0;
  for (auto family : mechsynth::test::kLinkageFamilies)
    for (std::uint64_t seed = 1; seed <= 8; ++seed) {
      CAPTURE(mechsynth::test::familyName(family));
      CAPTURE(seed);
      std::optional<Model> m;
      try {
        m.emplace(parseLinkage(mechsynth::test::randomLinkage(family, seed)));
      } catch (const std::exception&) {
        continue;  // a draw that does not assemble
      }
      checkSparseAgainstDense(*m);
      ++checked;
    }
  CHECK(checked >= 30);
}

TEST_CASE("rank by sparse QR: chains of parallelograms, flat (N ranks lost), and a redundant third crank") {
  for (int n : {1, 4, 40}) {
    CAPTURE(n);
    const Model m = parseLinkage(parallelogramChain(n));
    checkSparseAgainstDense(m);
  }
  // The A02 chain with its bars flat: every rocker along x, the couplers too.
  const Model a02 = loadLinkage(std::string(MECHSYNTH_SOURCE_DIR) + "/examples/nfourbar_40.linkage");
  Eigen::VectorXd flat = evaluateGeometry<double>(a02, std::span<const double>(a02.nominal())).q0;
  for (Eigen::Index b = 0; 3 * b < flat.size(); ++b) {
    const bool rocker = b <= 40;  // rockers first, then couplers, in the file's order
    const double x0 = rocker ? static_cast<double>(b) : static_cast<double>(b - 41) + 1.0;
    flat(3 * b) = x0 + 0.5, flat(3 * b + 1) = 0.0, flat(3 * b + 2) = 0.0;  // centroidal frames along x
  }
  const DofReport rep = analyseDof(Constraints::allRows(a02), [&] {
    auto g = evaluateGeometry<double>(a02, std::span<const double>(a02.nominal()));
    g.q0 = flat;
    return g;
  }(), 1e-9, 0);
  CHECK(rep.dof == 41);  // mobility 1 + 40 at the flat instant
  checkSparseAgainstDense(a02, flat);
  const Model rod = loadLinkage(std::string(MECHSYNTH_SOURCE_DIR) + "/examples/coupling_rod.linkage");
  checkSparseAgainstDense(rod);
}
