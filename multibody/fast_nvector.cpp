#include "multibody/fast_nvector.hpp"

#include <algorithm>
#include <cmath>

namespace mechsynth::multibody {

namespace {

inline sunindextype len(N_Vector v) { return NV_LENGTH_S(v); }
inline double* dat(N_Vector v) { return NV_DATA_S(v); }

void linearSum(double a, N_Vector x, double b, N_Vector y, N_Vector z) {
  const double* __restrict xd = dat(x);
  const double* __restrict yd = dat(y);
  double* zd = dat(z);
  for (sunindextype i = 0, n = len(z); i < n; ++i) zd[i] = a * xd[i] + b * yd[i];
}
void constant(double c, N_Vector z) { std::fill_n(dat(z), len(z), c); }
void prod(N_Vector x, N_Vector y, N_Vector z) {
  for (sunindextype i = 0, n = len(z); i < n; ++i) dat(z)[i] = dat(x)[i] * dat(y)[i];
}
void div(N_Vector x, N_Vector y, N_Vector z) {
  for (sunindextype i = 0, n = len(z); i < n; ++i) dat(z)[i] = dat(x)[i] / dat(y)[i];
}
void scale(double c, N_Vector x, N_Vector z) {
  const double* xd = dat(x);
  double* zd = dat(z);
  for (sunindextype i = 0, n = len(z); i < n; ++i) zd[i] = c * xd[i];
}
void absolute(N_Vector x, N_Vector z) {
  for (sunindextype i = 0, n = len(z); i < n; ++i) dat(z)[i] = std::abs(dat(x)[i]);
}
void inverse(N_Vector x, N_Vector z) {
  for (sunindextype i = 0, n = len(z); i < n; ++i) dat(z)[i] = 1.0 / dat(x)[i];
}
void addConst(N_Vector x, double b, N_Vector z) {
  for (sunindextype i = 0, n = len(z); i < n; ++i) dat(z)[i] = dat(x)[i] + b;
}
double dotProd(N_Vector x, N_Vector y) {
  double s = 0.0;
  for (sunindextype i = 0, n = len(x); i < n; ++i) s += dat(x)[i] * dat(y)[i];
  return s;
}
double maxNorm(N_Vector x) {
  double m = 0.0;
  for (sunindextype i = 0, n = len(x); i < n; ++i) m = std::max(m, std::abs(dat(x)[i]));
  return m;
}
double wSqrSum(N_Vector x, N_Vector w) {
  const double* xd = dat(x);
  const double* wd = dat(w);
  double s = 0.0;
  for (sunindextype i = 0, n = len(x); i < n; ++i) {
    const double p = xd[i] * wd[i];
    s += p * p;
  }
  return s;
}
double wSqrSumMask(N_Vector x, N_Vector w, N_Vector id) {
  const double* xd = dat(x);
  const double* wd = dat(w);
  const double* md = dat(id);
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
  double* zd = dat(z);
  // z may alias X[0]
  if (X[0] == z) {
    if (c[0] != 1.0)
      for (sunindextype i = 0; i < n; ++i) zd[i] *= c[0];
  } else {
    const double* x0 = dat(X[0]);
    for (sunindextype i = 0; i < n; ++i) zd[i] = c[0] * x0[i];
  }
  for (int k = 1; k < nv; ++k) {
    const double ck = c[k];
    if (ck == 0.0) continue;  // IDAGetDky at the step's end: y = phi_0 + 0 phi_1 + ...
    const double* xk = dat(X[k]);
    for (sunindextype i = 0; i < n; ++i) zd[i] += ck * xk[i];
  }
  return 0;
}
int scaleAddMulti(int nv, double* a, N_Vector x, N_Vector* Y, N_Vector* Z) {
  const double* xd = dat(x);
  const sunindextype n = len(x);
  for (int k = 0; k < nv; ++k) {
    const double* yd = dat(Y[k]);
    double* zd = dat(Z[k]);
    for (sunindextype i = 0; i < n; ++i) zd[i] = a[k] * xd[i] + yd[i];
  }
  return 0;
}
int dotProdMulti(int nv, N_Vector x, N_Vector* Y, double* d) {
  for (int k = 0; k < nv; ++k) d[k] = dotProd(x, Y[k]);
  return 0;
}
int linearSumArray(int nv, double a, N_Vector* X, double b, N_Vector* Y, N_Vector* Z) {
  for (int k = 0; k < nv; ++k) linearSum(a, X[k], b, Y[k], Z[k]);
  return 0;
}
int scaleArray(int nv, double* c, N_Vector* X, N_Vector* Z) {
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
  for (int k = 0; k < nv; ++k) {
    const sunindextype n = len(Z[k]);
    double* zd = dat(Z[k]);
    const double* x0 = dat(X[0][k]);
    if (X[0][k] == Z[k]) {
      for (sunindextype i = 0; i < n; ++i) zd[i] *= c[0];
    } else {
      for (sunindextype i = 0; i < n; ++i) zd[i] = c[0] * x0[i];
    }
    for (int j = 1; j < ns; ++j) {
      if (c[j] == 0.0) continue;
      const double* xj = dat(X[j][k]);
      for (sunindextype i = 0; i < n; ++i) zd[i] += c[j] * xj[i];
    }
  }
  return 0;
}

}  // namespace

N_Vector newFastSerialVector(sunindextype length, SUNContext ctx) {
  N_Vector v = N_VNew_Serial(length, ctx);
  if (!v) return nullptr;
  N_Vector_Ops o = v->ops;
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
