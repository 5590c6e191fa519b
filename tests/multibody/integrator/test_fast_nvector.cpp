// The project's serial N_Vector (fast_nvector.hpp): its array operations,
// which sweep arrays of consecutive clones as one block, give what the
// operations vector by vector give -- including IDAS's in-place update of its
// sensitivity history, whose chains read vectors updated just before.
#include <doctest/doctest.h>

#include <random>
#include <vector>

#include "mechsynth/multibody/integrator/fast_nvector.hpp"

using namespace mechsynth::multibody;

namespace {

struct Family {
  SUNContext ctx = nullptr;
  N_Vector tmpl = nullptr;
  explicit Family(sunindextype n) {
    REQUIRE(SUNContext_Create(nullptr, &ctx) == 0);
    tmpl = newFastSerialVector(n, ctx);
    REQUIRE(tmpl);
  }
  ~Family() {
    N_VDestroy(tmpl);
    SUNContext_Free(&ctx);
  }
};

std::vector<double> values(N_Vector v) {
  const double* d = N_VGetArrayPointer(v);
  return {d, d + N_VGetLength(v)};
}

void fill(N_Vector* V, int count, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < count; ++k)
    for (sunindextype i = 0; i < N_VGetLength(V[k]); ++i) N_VGetArrayPointer(V[k])[i] = u(rng);
}

}  // namespace

TEST_CASE("fast N_Vector: clones of one family are consecutive blocks, array operations equal the per-vector ones") {
  const sunindextype n = 6;
  const int ns = 6;
  Family f(n);
  std::mt19937_64 rng(3);
  N_Vector* X = N_VCloneVectorArray(ns, f.tmpl);
  N_Vector* Y = N_VCloneVectorArray(ns, f.tmpl);
  N_Vector* Z = N_VCloneVectorArray(ns, f.tmpl);
  for (int k = 1; k < ns; ++k) CHECK(N_VGetArrayPointer(X[k]) == N_VGetArrayPointer(X[0]) + k * n);
  fill(X, ns, rng), fill(Y, ns, rng);

  SUBCASE("linear sum, scale and linear combination of arrays") {
    N_VLinearSumVectorArray(ns, 0.5, X, -2.0, Y, Z);
    for (int k = 0; k < ns; ++k)
      for (sunindextype i = 0; i < n; ++i)
        CHECK(N_VGetArrayPointer(Z[k])[i] == 0.5 * N_VGetArrayPointer(X[k])[i] - 2.0 * N_VGetArrayPointer(Y[k])[i]);
    std::vector<double> c(ns, 3.0);
    N_VScaleVectorArray(ns, c.data(), X, Z);
    for (int k = 0; k < ns; ++k)
      for (sunindextype i = 0; i < n; ++i) CHECK(N_VGetArrayPointer(Z[k])[i] == 3.0 * N_VGetArrayPointer(X[k])[i]);
    // Z = 2 X + 0 Y - Z, in place on Z as the first term
    std::vector<std::vector<double>> z0;
    for (int k = 0; k < ns; ++k) z0.push_back(values(Z[k]));
    N_Vector* terms[3] = {Z, X, Y};
    double coef[3] = {-1.0, 2.0, 0.0};
    N_VLinearCombinationVectorArray(ns, 3, coef, terms, Z);
    for (int k = 0; k < ns; ++k)
      for (sunindextype i = 0; i < n; ++i)
        CHECK(N_VGetArrayPointer(Z[k])[i] == -z0[static_cast<size_t>(k)][static_cast<size_t>(i)] + 2.0 * N_VGetArrayPointer(X[k])[i]);
  }

  SUBCASE("IDAS's chained history update: phi_order += ee, phi_j += phi_{j+1}, chain by chain") {
    const int order = 3, K = order + 1;
    std::vector<N_Vector*> phi;
    for (int j = 0; j <= order; ++j) phi.push_back(N_VCloneVectorArray(ns, f.tmpl)), fill(phi.back(), ns, rng);
    N_Vector* ee = X;
    // the expected result, per chain in IDAS's order
    std::vector<std::vector<std::vector<double>>> want(static_cast<size_t>(K));
    for (int j = 0; j <= order; ++j)
      for (int s = 0; s < ns; ++s) want[static_cast<size_t>(j)].push_back(values(phi[static_cast<size_t>(j)][s]));
    for (int s = 0; s < ns; ++s) {
      const auto e = values(ee[s]);
      for (sunindextype i = 0; i < n; ++i) want[order][static_cast<size_t>(s)][static_cast<size_t>(i)] += e[static_cast<size_t>(i)];
      for (int j = order - 1; j >= 0; --j)
        for (sunindextype i = 0; i < n; ++i)
          want[static_cast<size_t>(j)][static_cast<size_t>(s)][static_cast<size_t>(i)] +=
              want[static_cast<size_t>(j + 1)][static_cast<size_t>(s)][static_cast<size_t>(i)];
    }
    std::vector<N_Vector> Xv, Zv;
    for (int s = 0; s < ns; ++s) {
      Zv.push_back(ee[s]);
      Xv.push_back(phi[order][s]);
      for (int j = 1; j <= order; ++j) {
        Zv.push_back(phi[static_cast<size_t>(order - j + 1)][s]);
        Xv.push_back(phi[static_cast<size_t>(order - j)][s]);
      }
    }
    N_VLinearSumVectorArray(ns * K, 1.0, Xv.data(), 1.0, Zv.data(), Xv.data());
    for (int j = 0; j <= order; ++j)
      for (int s = 0; s < ns; ++s) CHECK(values(phi[static_cast<size_t>(j)][s]) == want[static_cast<size_t>(j)][static_cast<size_t>(s)]);
    for (auto* a : phi) N_VDestroyVectorArray(a, ns);
  }

  SUBCASE("arrays that are not blocks take the per-vector path") {
    N_Vector mixed[3] = {Z[2], X[0], Y[5]};
    N_Vector src[3] = {X[1], Y[1], X[4]};
    const auto a = values(X[1]), b = values(Y[1]), c = values(X[4]);
    double coef[3] = {2.0, 2.0, 2.0};
    N_VScaleVectorArray(3, coef, src, mixed);
    CHECK(values(Z[2])[0] == 2.0 * a[0]);
    CHECK(values(X[0])[5] == 2.0 * b[5]);
    CHECK(values(Y[5])[3] == 2.0 * c[3]);
  }
  N_VDestroyVectorArray(X, ns);
  N_VDestroyVectorArray(Y, ns);
  N_VDestroyVectorArray(Z, ns);
}
