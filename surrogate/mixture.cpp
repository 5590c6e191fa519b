#include "mechsynth/surrogate/mixture.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace mechsynth::surrogate {

namespace {

// out: logits [0, K), means [K, K + K D), log sigmas [K + K D, K + 2 K D)
struct Layout {
  int K, D;
  int mean(int k, int d) const { return K + k * D + d; }
  int logSigma(int k, int d) const { return K + K * D + k * D + d; }
};

double heldLogSigma(float raw) { return std::clamp(static_cast<double>(raw), kLeastLogSigma, kMostLogSigma); }

}  // namespace

double mixtureLoss(const Mixture& m, const float* out, const double* u, double* grad) {
  const Layout L{m.components, m.parameters};
  const int K = L.K, D = L.D;
  constexpr double kHalfLog2Pi = 0.91893853320467274;
  // per component: log weight (unnormalised) and log density of u
  std::vector<double> a(static_cast<size_t>(K)), l(static_cast<size_t>(K));
  for (int k = 0; k < K; ++k) {
    a[static_cast<size_t>(k)] = out[k];
    double s = 0;
    for (int d = 0; d < D; ++d) {
      const double ls = heldLogSigma(out[L.logSigma(k, d)]), z = (u[d] - out[L.mean(k, d)]) * std::exp(-ls);
      s += -0.5 * z * z - ls - kHalfLog2Pi;
    }
    l[static_cast<size_t>(k)] = s;
  }
  auto logSumExp = [K](const std::vector<double>& v, const std::vector<double>* plus) {
    double top = -INFINITY;
    for (int k = 0; k < K; ++k) top = std::max(top, v[static_cast<size_t>(k)] + (plus ? (*plus)[static_cast<size_t>(k)] : 0.0));
    double s = 0;
    for (int k = 0; k < K; ++k) s += std::exp(v[static_cast<size_t>(k)] + (plus ? (*plus)[static_cast<size_t>(k)] : 0.0) - top);
    return top + std::log(s);
  };
  const double norm = logSumExp(a, nullptr), joint = logSumExp(a, &l);
  for (int k = 0; k < K; ++k) {
    const auto K_ = static_cast<size_t>(k);
    const double pi = std::exp(a[K_] - norm), gamma = std::exp(a[K_] + l[K_] - joint);  // prior and posterior share
    grad[k] = pi - gamma;
    for (int d = 0; d < D; ++d) {
      const float raw = out[L.logSigma(k, d)];
      const double ls = heldLogSigma(raw), z = (u[d] - out[L.mean(k, d)]) * std::exp(-ls);
      grad[L.mean(k, d)] = -gamma * z * std::exp(-ls);
      const bool held = raw < kLeastLogSigma || raw > kMostLogSigma;
      grad[L.logSigma(k, d)] = held ? 0.0 : -gamma * (z * z - 1.0);
    }
  }
  return norm - joint;
}

std::vector<MixtureComponent> mixtureComponents(const Mixture& m, const float* out) {
  const Layout L{m.components, m.parameters};
  double top = -INFINITY, s = 0;
  for (int k = 0; k < L.K; ++k) top = std::max(top, static_cast<double>(out[k]));
  for (int k = 0; k < L.K; ++k) s += std::exp(out[k] - top);
  std::vector<MixtureComponent> c(static_cast<size_t>(L.K));
  for (int k = 0; k < L.K; ++k) {
    auto& e = c[static_cast<size_t>(k)];
    e.weight = std::exp(out[k] - top) / s;
    for (int d = 0; d < L.D; ++d)
      e.mean.push_back(out[L.mean(k, d)]), e.sigma.push_back(std::exp(heldLogSigma(out[L.logSigma(k, d)])));
  }
  std::stable_sort(c.begin(), c.end(), [](const auto& x, const auto& y) { return x.weight > y.weight; });
  return c;
}

}  // namespace mechsynth::surrogate
