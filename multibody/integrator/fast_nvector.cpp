#include "mechsynth/multibody/integrator/fast_nvector.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <vector>

namespace mechsynth::multibody {

namespace {

// Clones take their data from one arena per family (the template and all its
// clones), one after another: IDAS creates each of its vector arrays with
// N_VCloneVectorArray, count clones in a row, so every such array is one
// block and the array operations below run as one loop over all of it
// instead of one short loop per vector (6 of 6 entries for the four-bar's
// sensitivities). The arena lives as long as its last vector.
struct Arena {
  static constexpr sunindextype kChunk = 128;  // vectors per chunk
  explicit Arena(sunindextype length) : n(length) {}
  double* take() {
    if (used == kChunk) {
      chunks.push_back(std::make_unique<double[]>(static_cast<size_t>(kChunk * n)));
      used = 0;
    }
    return chunks.back().get() + used++ * n;
  }
  sunindextype n;
  std::vector<std::unique_ptr<double[]>> chunks;
  sunindextype used = kChunk;  // in the last chunk
  int refs = 0;
};

// SUNDIALS' serial content first (pointer-interconvertible: every serial
// routine and N_VGetArrayPointer read it), then the arena.
struct Content {
  _N_VectorContent_Serial serial;
  Arena* arena;
};
Arena* arenaOf(N_Vector v) { return reinterpret_cast<Content*>(v->content)->arena; }

N_Vector cloneEmpty(N_Vector w) {
  if (!w) return nullptr;
  N_Vector v = N_VNewEmpty(w->sunctx);
  if (!v) return nullptr;
  if (N_VCopyOps(w, v)) {
    N_VFreeEmpty(v);
    return nullptr;
  }
  Arena* a = arenaOf(w);
  ++a->refs;
  v->content = new Content{{NV_LENGTH_S(w), SUNFALSE, nullptr}, a};
  return v;
}
N_Vector clone(N_Vector w) {
  N_Vector v = cloneEmpty(w);
  if (v) NV_DATA_S(v) = arenaOf(v)->take();
  return v;
}
void destroy(N_Vector v) {
  if (!v) return;
  if (v->content) {
    auto* c = reinterpret_cast<Content*>(v->content);
    Arena* a = c->arena;
    delete c;
    v->content = nullptr;
    if (--a->refs == 0) delete a;
  }
  N_VFreeEmpty(v);
}

inline sunindextype len(N_Vector v) { return NV_LENGTH_S(v); }

void linearSum(double a, N_Vector x, double b, N_Vector y, N_Vector z) {
  const double* __restrict xd = serialData(x);
  const double* __restrict yd = serialData(y);
  double* zd = serialData(z);
  for (sunindextype i = 0, n = len(z); i < n; ++i) zd[i] = a * xd[i] + b * yd[i];
}
void constant(double c, N_Vector z) { std::fill_n(serialData(z), len(z), c); }
void prod(N_Vector x, N_Vector y, N_Vector z) {
  for (sunindextype i = 0, n = len(z); i < n; ++i) serialData(z)[i] = serialData(x)[i] * serialData(y)[i];
}
void div(N_Vector x, N_Vector y, N_Vector z) {
  for (sunindextype i = 0, n = len(z); i < n; ++i) serialData(z)[i] = serialData(x)[i] / serialData(y)[i];
}
void scale(double c, N_Vector x, N_Vector z) {
  const double* xd = serialData(x);
  double* zd = serialData(z);
  for (sunindextype i = 0, n = len(z); i < n; ++i) zd[i] = c * xd[i];
}
void absolute(N_Vector x, N_Vector z) {
  for (sunindextype i = 0, n = len(z); i < n; ++i) serialData(z)[i] = std::abs(serialData(x)[i]);
}
void inverse(N_Vector x, N_Vector z) {
  for (sunindextype i = 0, n = len(z); i < n; ++i) serialData(z)[i] = 1.0 / serialData(x)[i];
}
void addConst(N_Vector x, double b, N_Vector z) {
  for (sunindextype i = 0, n = len(z); i < n; ++i) serialData(z)[i] = serialData(x)[i] + b;
}
double dotProd(N_Vector x, N_Vector y) {
  double s = 0.0;
  for (sunindextype i = 0, n = len(x); i < n; ++i) s += serialData(x)[i] * serialData(y)[i];
  return s;
}
double maxNorm(N_Vector x) {
  double m = 0.0;
  for (sunindextype i = 0, n = len(x); i < n; ++i) m = std::max(m, std::abs(serialData(x)[i]));
  return m;
}
double wSqrSum(N_Vector x, N_Vector w) {
  const double* xd = serialData(x);
  const double* wd = serialData(w);
  double s = 0.0;
  for (sunindextype i = 0, n = len(x); i < n; ++i) {
    const double p = xd[i] * wd[i];
    s += p * p;
  }
  return s;
}
double wSqrSumMask(N_Vector x, N_Vector w, N_Vector id) {
  const double* xd = serialData(x);
  const double* wd = serialData(w);
  const double* md = serialData(id);
  double s = 0.0;
  for (sunindextype i = 0, n = len(x); i < n; ++i) {
    const double p = md[i] > 0.0 ? xd[i] * wd[i] : 0.0;
    s += p * p;
  }
  return s;
}
double wrmsNorm(N_Vector x, N_Vector w) { return std::sqrt(wSqrSum(x, w) / static_cast<double>(len(x))); }
double wrmsNormMask(N_Vector x, N_Vector w, N_Vector id) {
  return std::sqrt(wSqrSumMask(x, w, id) / static_cast<double>(len(x)));
}

int linearCombination(int nv, double* c, N_Vector* X, N_Vector z) {
  const sunindextype n = len(z);
  double* zd = serialData(z);
  // z may alias X[0]
  if (X[0] == z) {
    if (c[0] != 1.0)
      for (sunindextype i = 0; i < n; ++i) zd[i] *= c[0];
  } else {
    const double* x0 = serialData(X[0]);
    for (sunindextype i = 0; i < n; ++i) zd[i] = c[0] * x0[i];
  }
  for (int k = 1; k < nv; ++k) {
    const double ck = c[k];
    if (ck == 0.0) continue;  // IDAS interpolating at a step's end: y = phi_0 + 0 phi_1 + ...
    const double* xk = serialData(X[k]);
    for (sunindextype i = 0; i < n; ++i) zd[i] += ck * xk[i];
  }
  return 0;
}
int scaleAddMulti(int nv, double* a, N_Vector x, N_Vector* Y, N_Vector* Z) {
  const double* xd = serialData(x);
  const sunindextype n = len(x);
  for (int k = 0; k < nv; ++k) {
    const double* yd = serialData(Y[k]);
    double* zd = serialData(Z[k]);
    for (sunindextype i = 0; i < n; ++i) zd[i] = a[k] * xd[i] + yd[i];
  }
  return 0;
}
int dotProdMulti(int nv, N_Vector x, N_Vector* Y, double* d) {
  for (int k = 0; k < nv; ++k) d[k] = dotProd(x, Y[k]);
  return 0;
}
// The data of V[0..nv) as one block (nullptr unless each vector's data
// follows the one before), and whether two blocks of m entries are the same
// or do not overlap (then a single loop over them means the per-vector ones).
double* block(N_Vector* V, int nv) {
  double* d = serialData(V[0]);
  const sunindextype n = len(V[0]);
  for (int k = 1; k < nv; ++k)
    if (serialData(V[k]) != d + k * n) return nullptr;
  return d;
}
bool apart(const double* a, const double* b, sunindextype m) { return a + m <= b || b + m <= a; }
bool sameOrApart(const double* a, const double* b, sunindextype m) { return a == b || apart(a, b, m); }

// IDAS's update of its sensitivity history (IDACompleteStep) is one call of
// Ns chains of K = order + 1 vectors, chain s in place: X[sK + j] = a X[sK + j]
// + b Y[sK + j], where Y[sK + j] is X[sK + j - 1] (updated just before) or a
// vector apart. Position j of all chains is one block (a history array of
// IDAS): run the update position by position, each over one block. False if
// the arrays do not have that shape.
bool chainedLinearSumInPlace(int nv, double a, N_Vector* X, double b, N_Vector* Y) {
  const sunindextype n = len(X[0]);
  int K = 2;
  while (K < nv && serialData(X[K]) != serialData(X[0]) + n) ++K;
  if (K >= nv || nv % K != 0) return false;
  const int chains = nv / K;
  const sunindextype m = chains * n;  // a position's block
  std::array<double*, 8> x{};
  std::array<const double*, 8> y{};
  if (K > static_cast<int>(x.size())) return false;
  for (int j = 0; j < K; ++j) {
    x[static_cast<size_t>(j)] = serialData(X[j]);
    y[static_cast<size_t>(j)] = serialData(Y[j]);
    for (int c = 1; c < chains; ++c) {
      const int k = c * K + j;
      if (serialData(X[k]) != serialData(X[j]) + c * n || serialData(Y[k]) != serialData(Y[j]) + c * n) return false;
    }
  }
  for (int j = 0; j < K; ++j) {
    for (int i = 0; i < K; ++i) {
      const double* xi = x[static_cast<size_t>(i)];
      if (i != j && !apart(xi, x[static_cast<size_t>(j)], m)) return false;
      // Y's block j is X's block i < j (updated before, in either order) or apart from it.
      if (y[static_cast<size_t>(j)] == xi ? i >= j : !apart(xi, y[static_cast<size_t>(j)], m)) return false;
    }
  }
  for (int j = 0; j < K; ++j) {
    double* xj = x[static_cast<size_t>(j)];
    const double* yj = y[static_cast<size_t>(j)];
    for (sunindextype i = 0; i < m; ++i) xj[i] = a * xj[i] + b * yj[i];
  }
  return true;
}

int linearSumArray(int nv, double a, N_Vector* X, double b, N_Vector* Y, N_Vector* Z) {
  const double *x = block(X, nv), *y = block(Y, nv);
  double* z = block(Z, nv);
  const sunindextype m = nv * len(Z[0]);
  if (x && y && z && sameOrApart(x, z, m) && sameOrApart(y, z, m)) {
    for (sunindextype i = 0; i < m; ++i) z[i] = a * x[i] + b * y[i];
    return 0;
  }
  if (nv > 2 && X == Z && chainedLinearSumInPlace(nv, a, X, b, Y)) return 0;
  for (int k = 0; k < nv; ++k) linearSum(a, X[k], b, Y[k], Z[k]);
  return 0;
}
int scaleArray(int nv, double* c, N_Vector* X, N_Vector* Z) {
  if (std::all_of(c, c + nv, [&](double ck) { return ck == c[0]; })) {
    const double* x = block(X, nv);
    double* z = block(Z, nv);
    const sunindextype m = nv * len(Z[0]);
    if (x && z && sameOrApart(x, z, m)) {
      for (sunindextype i = 0; i < m; ++i) z[i] = c[0] * x[i];
      return 0;
    }
  }
  for (int k = 0; k < nv; ++k) scale(c[k], X[k], Z[k]);
  return 0;
}
int constArray(int nv, double c, N_Vector* Z) {
  for (int k = 0; k < nv; ++k) constant(c, Z[k]);
  return 0;
}
int wrmsNormArray(int nv, N_Vector* X, N_Vector* W, double* nrm) {
  for (int k = 0; k < nv; ++k) nrm[k] = wrmsNorm(X[k], W[k]);
  return 0;
}
int wrmsNormMaskArray(int nv, N_Vector* X, N_Vector* W, N_Vector id, double* nrm) {
  for (int k = 0; k < nv; ++k) nrm[k] = wrmsNormMask(X[k], W[k], id);
  return 0;
}
int scaleAddMultiArray(int nv, int ns, double* a, N_Vector* X, N_Vector** Y, N_Vector** Z) {
  // Z[j][k] = a[j] X[k] + Y[j][k]
  for (int k = 0; k < nv; ++k)
    for (int j = 0; j < ns; ++j) linearSum(a[j], X[k], 1.0, Y[j][k], Z[j][k]);
  return 0;
}
int linearCombinationArray(int nv, int ns, double* c, N_Vector** X, N_Vector* Z) {
  // Z[k] = sum_j c[j] X[j][k]
  if (double* z = block(Z, nv)) {
    const sunindextype m = nv * len(Z[0]);
    bool blocks = true;
    for (int j = 0; j < ns && blocks; ++j) {
      const double* x = block(X[j], nv);
      blocks = x && (j == 0 ? sameOrApart(x, z, m) : apart(x, z, m));
    }
    if (blocks) {
      const double* x0 = serialData(X[0][0]);
      if (x0 == z) {
        for (sunindextype i = 0; i < m; ++i) z[i] *= c[0];
      } else {
        for (sunindextype i = 0; i < m; ++i) z[i] = c[0] * x0[i];
      }
      for (int j = 1; j < ns; ++j) {
        if (c[j] == 0.0) continue;
        const double* __restrict xj = serialData(X[j][0]);
        const double cj = c[j];
        for (sunindextype i = 0; i < m; ++i) z[i] += cj * xj[i];
      }
      return 0;
    }
  }
  for (int k = 0; k < nv; ++k) {
    const sunindextype n = len(Z[k]);
    double* zd = serialData(Z[k]);
    const double* x0 = serialData(X[0][k]);
    if (X[0][k] == Z[k]) {
      for (sunindextype i = 0; i < n; ++i) zd[i] *= c[0];
    } else {
      for (sunindextype i = 0; i < n; ++i) zd[i] = c[0] * x0[i];
    }
    for (int j = 1; j < ns; ++j) {
      if (c[j] == 0.0) continue;
      const double* xj = serialData(X[j][k]);
      for (sunindextype i = 0; i < n; ++i) zd[i] += c[j] * xj[i];
    }
  }
  return 0;
}

}  // namespace

N_Vector newFastSerialVector(sunindextype length, SUNContext ctx) {
  N_Vector v = N_VNewEmpty_Serial(length, ctx);
  if (!v) return nullptr;
  free(v->content);  // the serial content, without data: replaced by one with an arena
  auto* arena = new Arena(length);
  arena->refs = 1;
  v->content = new Content{{length, SUNFALSE, arena->take()}, arena};
  N_Vector_Ops o = v->ops;
  o->nvclone = clone;
  o->nvcloneempty = cloneEmpty;
  o->nvdestroy = destroy;
  o->nvlinearsum = linearSum;
  o->nvconst = constant;
  o->nvprod = prod;
  o->nvdiv = div;
  o->nvscale = scale;
  o->nvabs = absolute;
  o->nvinv = inverse;
  o->nvaddconst = addConst;
  o->nvdotprod = dotProd;
  o->nvmaxnorm = maxNorm;
  o->nvwrmsnorm = wrmsNorm;
  o->nvwrmsnormmask = wrmsNormMask;
  o->nvwsqrsumlocal = wSqrSum;
  o->nvwsqrsummasklocal = wSqrSumMask;
  o->nvdotprodlocal = dotProd;
  o->nvmaxnormlocal = maxNorm;
  o->nvlinearcombination = linearCombination;
  o->nvscaleaddmulti = scaleAddMulti;
  o->nvdotprodmulti = dotProdMulti;
  o->nvlinearsumvectorarray = linearSumArray;
  o->nvscalevectorarray = scaleArray;
  o->nvconstvectorarray = constArray;
  o->nvwrmsnormvectorarray = wrmsNormArray;
  o->nvwrmsnormmaskvectorarray = wrmsNormMaskArray;
  o->nvscaleaddmultivectorarray = scaleAddMultiArray;
  o->nvlinearcombinationvectorarray = linearCombinationArray;
  return v;
}

}  // namespace mechsynth::multibody
