#include "mechsynth/surrogate/cvae.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "mechsynth/surrogate/activation.hpp"
#include "mechsynth/surrogate/dense.hpp"
#include "mechsynth/surrogate/init.hpp"

namespace mechsynth::surrogate {

namespace {

double heldLogVar(float raw) { return std::clamp(static_cast<double>(raw), kCvaeLeastLogVar, kCvaeMostLogVar); }
bool held(float raw) { return raw < kCvaeLeastLogVar || raw > kCvaeMostLogVar; }

uint64_t splitmix(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// the standard normal quantile (Acklam's rational approximation, relative error 1.2e-9)
double normalQuantile(double p) {
  static const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02, -2.759285104469687e+02,
                             1.383577518672690e+02, -3.066479806614716e+01, 2.506628277459239e+00};
  static const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                             6.680131188771972e+01, -1.328068155288572e+01};
  static const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                             -2.549732539343734e+00, 4.374664141464968e+00, 2.938163982698783e+00};
  static const double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00, 3.754408661907416e+00};
  const double lo = 0.02425;
  if (p < lo) {
    const double q = std::sqrt(-2 * std::log(p));
    return (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) / ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  }
  if (p > 1 - lo) return -normalQuantile(1 - p);
  const double q = p - 0.5, r = q * q;
  return (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
         (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
}

double halton(int index, int base) {
  double f = 1, r = 0;
  for (int i = index; i > 0; i /= base) f /= base, r += f * (i % base);
  return r;
}

}  // namespace

Sequential<float> cvaeEncoder(int features, int parameters, const Cvae& c) {
  Sequential<float> s;
  s.add(std::make_unique<Dense<float>>(features + parameters, c.hidden))
      .add(std::make_unique<Activation<float>>(ActivationKind::Relu))
      .add(std::make_unique<Dense<float>>(c.hidden, 2 * c.latent));
  return s;
}

Sequential<float> cvaeDecoder(int features, int parameters, const Cvae& c) {
  Sequential<float> s;
  s.add(std::make_unique<Dense<float>>(features + c.latent, c.hidden))
      .add(std::make_unique<Activation<float>>(ActivationKind::Relu))
      .add(std::make_unique<Dense<float>>(c.hidden, parameters));
  return s;
}

void initialiseCvae(Sequential<float>& encoder, Sequential<float>& decoder, uint64_t seed) {
  std::mt19937_64 rng(seed ^ 0x63766165ULL);
  for (Sequential<float>* s : {&encoder, &decoder})
    for (Seq<float>* w : s->weights()) {
      if (w->rows() == 1) w->setZero();  // a bias
      else glorotUniform(*w, static_cast<double>(w->rows()), static_cast<double>(w->cols()), rng);
    }
}

std::vector<std::vector<double>> cvaeLatents(int latent, int count) {
  static const int primes[] = {2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41, 43, 47, 53};
  std::vector<std::vector<double>> z(static_cast<size_t>(count), std::vector<double>(static_cast<size_t>(latent), 0.0));
  // Halton from index 2: index 1 is 1/2 in base 2, the mode again
  for (int k = 1; k < count; ++k)
    for (int j = 0; j < latent; ++j) z[static_cast<size_t>(k)][static_cast<size_t>(j)] = normalQuantile(halton(k + 1, primes[j % 16]));
  return z;
}

double cvaeNoise(uint64_t seed, int epoch, int64_t row, int k) {
  const uint64_t h = splitmix(splitmix(splitmix(seed) ^ static_cast<uint64_t>(epoch)) ^ static_cast<uint64_t>(row)) ^
                     static_cast<uint64_t>(k);
  const uint64_t a = splitmix(h), b = splitmix(h + 1);
  const double u1 = (static_cast<double>(a >> 11) + 0.5) * 0x1.0p-53, u2 = static_cast<double>(b >> 11) * 0x1.0p-53;
  return std::sqrt(-2 * std::log(u1)) * std::cos(2 * M_PI * u2);  // Box-Muller
}

void cvaeLatent(int latent, const float* encoded, const double* noise, float* z) {
  for (int j = 0; j < latent; ++j)
    z[j] = static_cast<float>(encoded[j] + std::exp(0.5 * heldLogVar(encoded[latent + j])) * noise[j]);
}

CvaeLoss cvaeLoss(int latent, const float* encoded, int parameters, const float* decoded, const double* u,
                  double* dDecoded) {
  CvaeLoss l;
  const double s2 = kCvaeSigma * kCvaeSigma;
  for (int j = 0; j < parameters; ++j) {
    const double e = decoded[j] - u[j];
    l.reconstruction += e * e / (2 * s2);
    dDecoded[j] = e / s2;
  }
  for (int j = 0; j < latent; ++j) {
    const double mu = encoded[j], lv = heldLogVar(encoded[latent + j]);
    l.kl += 0.5 * (mu * mu + std::exp(lv) - 1 - lv);
  }
  return l;
}

void cvaeEncoderGradient(int latent, const float* encoded, const double* noise, const float* dz, double scale,
                         float* dEncoded) {
  for (int j = 0; j < latent; ++j) {
    const double mu = encoded[j], lv = heldLogVar(encoded[latent + j]), sd = std::exp(0.5 * lv);
    dEncoded[j] = static_cast<float>(dz[j] + scale * mu);
    dEncoded[latent + j] =
        held(encoded[latent + j]) ? 0.0f : static_cast<float>(dz[j] * noise[j] * 0.5 * sd + scale * 0.5 * (std::exp(lv) - 1));
  }
}

}  // namespace mechsynth::surrogate
