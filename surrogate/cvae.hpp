// A conditional variational autoencoder head (Sohn, Lee and Yan 2015), the
// second generative inverse beside the mixture (mixture.hpp). The network's
// reading of a target, h (its last layer's H outputs), conditions both
// halves: the encoder q(z | h, u) = N(mu, diag exp(log var)) of the true
// normalised parameters u, and the decoder u_hat(h, z). Training maximises
// the evidence lower bound with the reparameterisation z = mu + exp(lv/2) e:
//
//   L = |u_hat - u|^2 / (2 sigma^2) + KL(q || N(0, I)),
//   KL = 1/2 sum (mu^2 + exp(lv) - 1 - lv),
//
// sigma the decoder's spread in normalised units. At inference the prior's
// points z_k (z = 0, then a Halton sequence through the normal quantile)
// decode into K candidates: distinct answers where the data hold several.
#pragma once

#include <cstdint>
#include <vector>

#include "mechsynth/surrogate/sequential.hpp"

namespace mechsynth::surrogate {

struct Cvae {
  int latent = 0;       ///< Z (0: no CVAE)
  int hidden = 64;      ///< units of the encoder's and the decoder's hidden layer
  int candidates = 8;   ///< K decoded per target
};

/// The network's outputs the halves are conditioned on (its reading of a target).
inline constexpr int kCvaeFeatures = 32;
/// The decoder's spread [normalised units] in the reconstruction term.
inline constexpr double kCvaeSigma = 0.05;
/// The encoder's log variances are held in [kCvaeLeastLogVar, kCvaeMostLogVar] (no gradient beyond).
inline constexpr double kCvaeLeastLogVar = -12.0, kCvaeMostLogVar = 4.0;

/// Dense(H + D -> hidden), ReLU, Dense(hidden -> 2 Z): mu, then log var.
Sequential<float> cvaeEncoder(int features, int parameters, const Cvae& c);
/// Dense(H + Z -> hidden), ReLU, Dense(hidden -> D).
Sequential<float> cvaeDecoder(int features, int parameters, const Cvae& c);
/// Glorot-uniform kernels, zero biases, from `seed`.
void initialiseCvae(Sequential<float>& encoder, Sequential<float>& decoder, uint64_t seed);

/// The K latent points decoded at inference: the prior's mode, then a
/// Halton sequence (from its second point) in Z dimensions mapped through
/// the normal quantile.
std::vector<std::vector<double>> cvaeLatents(int latent, int count);

/// A standard normal draw fixed by (seed, epoch, row, k): a sample's noise
/// does not depend on which thread or rank trains it.
double cvaeNoise(uint64_t seed, int epoch, int64_t row, int k);

/// One sample's ELBO terms from the encoder's outputs (2 Z: mu, log var)
/// and the decoder's output u_hat against u, with dL/du_hat into dDecoded.
struct CvaeLoss {
  double reconstruction = 0, kl = 0;
};
CvaeLoss cvaeLoss(int latent, const float* encoded, int parameters, const float* decoded, const double* u,
                  double* dDecoded);
/// dL/d(encoder outputs) from dL/dz (the decoder's input gradient at z)
/// and the KL term's, the latter times `scale` (the batch mean's 1/N).
void cvaeEncoderGradient(int latent, const float* encoded, const double* noise, const float* dz, double scale,
                         float* dEncoded);
/// z = mu + exp(lv / 2) e (lv held as in the loss).
void cvaeLatent(int latent, const float* encoded, const double* noise, float* z);

}  // namespace mechsynth::surrogate
