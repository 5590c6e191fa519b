// The trained network's predictions: one trajectory's parameters, or every
// candidate of a mixture or a CVAE.
#include "mechsynth/surrogate/trainer.hpp"

#include <algorithm>
#include <cmath>

namespace mechsynth::surrogate {

void batchInput(const SurrogateModel& m, const float* const* traj, Eigen::Index n, Eigen::Index steps, Seq<float>& in) {
  in.resize(steps * n, 2);
  const float o0 = static_cast<float>(m.input_offset[0]), o1 = static_cast<float>(m.input_offset[1]);
  const float s0 = static_cast<float>(1.0 / m.input_scale[0]), s1 = static_cast<float>(1.0 / m.input_scale[1]);
  for (Eigen::Index b = 0; b < n; ++b)
    for (Eigen::Index t = 0; t < steps; ++t) {
      in(t * n + b, 0) = (traj[b][2 * t] - o0) * s0;
      in(t * n + b, 1) = (traj[b][2 * t + 1] - o1) * s1;
    }
}

std::vector<std::vector<double>> predictCandidates(const SurrogateModel& m, const float* trajectory) {
  Trace<float> tr;
  Seq<float> in;
  batchInput(m, &trajectory, 1, m.arch.steps, in);
  m.net.forward(in, tr, 1);
  const Seq<float> out = tr.output.row(0);
  auto physical = [&m](auto u) {
    std::vector<double> p(m.names.size());
    for (size_t j = 0; j < p.size(); ++j) p[j] = m.lower[j] + static_cast<double>(u(j)) * (m.upper[j] - m.lower[j]);
    return p;
  };
  if (m.cvae.latent > 0) {
    // the prior's K points decoded in one batch
    const std::vector<std::vector<double>> z = cvaeLatents(m.cvae.latent, m.cvae.candidates);
    const auto K = static_cast<Eigen::Index>(z.size()), H = out.cols();
    Seq<float> dec(K, H + m.cvae.latent);
    for (Eigen::Index k = 0; k < K; ++k) {
      dec.row(k).head(H) = out.row(0);
      for (int j = 0; j < m.cvae.latent; ++j) dec(k, H + j) = static_cast<float>(z[static_cast<size_t>(k)][static_cast<size_t>(j)]);
    }
    Trace<float> dt;
    m.decoder.forward(dec, dt, K);
    std::vector<std::vector<double>> c;
    for (Eigen::Index k = 0; k < K; ++k) c.push_back(physical([&dt, k](size_t j) { return dt.output(k, static_cast<Eigen::Index>(j)); }));
    return c;
  }
  if (m.mixture == 0) return {physical([&out](size_t j) { return out(0, static_cast<Eigen::Index>(j)); })};
  std::vector<std::vector<double>> c;
  for (const MixtureComponent& k : mixtureComponents(m.mixtureHead(), out.data()))
    c.push_back(physical([&k](size_t j) { return k.mean[j]; }));
  return c;
}

std::vector<double> predict(const SurrogateModel& m, const float* trajectory) {
  return predictCandidates(m, trajectory).front();
}

}  // namespace mechsynth::surrogate
