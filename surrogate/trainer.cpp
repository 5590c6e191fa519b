#include "mechsynth/surrogate/trainer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>

#include "mechsynth/common/checksum.hpp"
#include "mechsynth/surrogate/init.hpp"
#include "mechsynth/common/errors.hpp"

namespace mechsynth::surrogate {

namespace {

uint64_t splitmix64(uint64_t& s) {
  uint64_t z = (s += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

/// Fisher-Yates with our own generator, so the order is the same with any standard library.
void shuffle(std::vector<int64_t>& v, uint64_t seed, uint64_t stream) {
  uint64_t s = seed * 0x9e3779b97f4a7c15ULL ^ (stream + 0x632be59bd9b4e019ULL);
  for (size_t i = v.size(); i > 1; --i) {
    const auto j = static_cast<size_t>(splitmix64(s) % i);  // bias ~ i / 2^64
    std::swap(v[i - 1], v[j]);
  }
}

constexpr uint64_t kSplitStream = 1, kEpochStream = 1000;

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

bool TrainOptions::isValid(std::string* why) const {
  if (!(lambda >= 0.0 && lambda <= 1.0)) return common::invalid(why, "lambda must lie in [0, 1]");
  if (epochs < 1 || batch < 1 || threads < 1) return common::invalid(why, "epochs, batch and threads must be positive");
  if (!(validation_fraction >= 0.0 && validation_fraction < 1.0))
    return common::invalid(why, "the validation share must lie in [0, 1)");
  if (rmse_samples < 0) return common::invalid(why, "the RMSE samples must not be negative");
  if (!(std::isfinite(length_scale) && length_scale > 0)) return common::invalid(why, "the length scale must be positive");
  if (!(lr_decay >= 0 && lr_decay <= 1)) return common::invalid(why, "lr_decay must lie in [0, 1]");
  if (std::string a; !adam.isValid(&a)) return common::invalid(why, a);
  return true;
}

std::string TrainOptions::describe() const {
  std::ostringstream os;
  os.precision(10);
  os << "lambda=" << lambda << " batch=" << batch << (adam.sgd ? " optimizer=sgd momentum=" : " optimizer=adam")
     << (adam.sgd ? std::to_string(adam.momentum) : "") << " lr=" << adam.learning_rate << " lr_decay=" << lr_decay
     << " clip_norm=" << adam.clip_norm << " seed=" << seed << " parts=" << parts()
     << " validation=" << validation_fraction << " rmse_samples=" << rmse_samples
     << " length_scale_mm=" << length_scale
     << " | L = (1-lambda) mean_i sum_j (a_ij-u_ij)^2 + lambda mean_i mean_k |E_ik-Ehat_ik|^2/s^2,"
        " u = (p-lower)/(upper-lower), singular prediction -> data term";
  return os.str();
}

struct Trainer::Workspace {
  Trace<float> trace;
  // a CVAE's halves: their inputs, traces, output gradients, own gradients and the samples' noise
  Seq<float> encIn, decIn, dEnc, dDec, dFeatures;
  Trace<float> encTrace, decTrace;
  std::vector<std::vector<Seq<float>>> encGrads, decGrads;
  std::vector<double> noise;
  Seq<float> input, dout;
  std::vector<std::vector<Seq<float>>> grads;
  std::vector<const float*> inputs;
};

struct Trainer::PartResult {
  double data = 0, physics = 0, total = 0;
  int64_t valid = 0, invalid = 0;
  std::vector<double> rmse;  ///< per valid sample, mm (validation)
  void add(const PartResult& o) {
    data += o.data, physics += o.physics, total += o.total, valid += o.valid, invalid += o.invalid;
    rmse.insert(rmse.end(), o.rmse.begin(), o.rmse.end());
  }
};

Trainer::Trainer(SurrogateModel& model, const TrainingData& data, const PhysicsTerm* physics, TrainOptions options)
    : model_(model), data_(data), physics_(physics), o_(options), adam_(options.adam), pool_(options.threads) {
  if (!physics_ && (o_.lambda > 0 || o_.rmse_samples > 0))
    throw std::invalid_argument("a physics term is needed for lambda > 0 or the validation RMSE");
  if (std::string why; !o_.isValid(&why)) throw std::invalid_argument("training options: " + why);
  const int64_t P = static_cast<int64_t>(model_.names.size());
  const int64_t outputs = model_.mixture > 0 ? model_.mixtureHead().outputs() : model_.cvae.latent > 0 ? model_.arch.outputs : P;
  if (data_.trajectoryFloats() != 2 * model_.arch.steps || outputs != model_.arch.outputs || P < 1)
    throw std::invalid_argument("the network's shape does not match the data");
  if ((model_.mixture > 0 || model_.cvae.latent > 0) && (o_.lambda > 0 || o_.rmse_samples > 0))
    throw std::invalid_argument("a mixture or CVAE network trains on its likelihood alone (lambda 0, no validation RMSE)");
  for (int k = 0; k < pool_.size(); ++k) {
    ws_.push_back(std::make_unique<Workspace>());
    ws_.back()->grads = model_.zeroGradients();
    ws_.back()->encGrads = model_.encoder.zeroGradients(), ws_.back()->decGrads = model_.decoder.zeroGradients();
  }
  std::vector<int64_t> all(static_cast<size_t>(data_.size()));
  for (size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int64_t>(i);
  shuffle(all, o_.seed, kSplitStream);
  const auto nval = static_cast<size_t>(std::llround(o_.validation_fraction * static_cast<double>(all.size())));
  val_.assign(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(nval));
  train_.assign(all.begin() + static_cast<std::ptrdiff_t>(nval), all.end());
  if (train_.empty()) throw std::invalid_argument("no training samples left after the validation split");
  // the data's fingerprint for checkpoints, once (a pass over every parameter row)
  for (int64_t i = 0; i < data_.size(); ++i)
    data_hash_ ^= common::xxh3({reinterpret_cast<const char*>(data_.params(i)), static_cast<size_t>(P) * sizeof(double)}) +
                  static_cast<uint64_t>(i);
}

Trainer::~Trainer() = default;

void Trainer::initialise() {
  initialisePaperNetwork(model_.net, model_.arch, o_.seed);
  if (model_.cvae.latent > 0) initialiseCvae(model_.encoder, model_.decoder, o_.seed);
  // per channel mean and standard deviation over the training split
  double s[2] = {0, 0}, q[2] = {0, 0};
  const int64_t F = data_.trajectoryFloats();
  for (const int64_t i : train_) {
    const float* t = data_.trajectory(i);
    for (int64_t k = 0; k < F; ++k) s[k % 2] += t[k], q[k % 2] += static_cast<double>(t[k]) * t[k];
  }
  const double n = static_cast<double>(train_.size()) * static_cast<double>(F / 2);
  model_.input_offset.assign(2, 0.0), model_.input_scale.assign(2, 1.0);
  for (int c = 0; c < 2; ++c) {
    model_.input_offset[c] = s[c] / n;
    const double var = q[c] / n - (s[c] / n) * (s[c] / n);
    model_.input_scale[c] = var > 1e-12 ? std::sqrt(var) : 1.0;
  }
  adam_ = Adam<float>(o_.adam);
  history_.clear();
  start_tag_.clear();
}

void Trainer::initialiseFrom(SurrogateModel start, const std::string& tag) {
  if (start.names != model_.names || start.arch.steps != model_.arch.steps ||
      start.parameterCount() != model_.parameterCount() || start.cvae.latent != model_.cvae.latent ||
      start.input_offset.size() != 2 ||
      start.input_scale.size() != 2)
    throw std::invalid_argument("the starting network does not fit this run (other parameters, samples or shape)");
  if (start.lower != model_.lower || start.upper != model_.upper)
    throw std::invalid_argument("the starting network was trained on other parameter ranges");
  model_ = std::move(start);
  adam_ = Adam<float>(o_.adam);
  history_.clear();
  start_tag_ = tag;
}

// One worker's part of a batch: forward, per-sample losses and dL/du, and
// (when training) backward into ws.grads. `batch` is the whole batch's size,
// the N of the means.
void Trainer::part(const int64_t* rows, int64_t count, int64_t batch, Workspace& ws, PartResult& r, bool train,
                   bool physics) {
  r = PartResult{};
  // zeroed first: an empty part (a batch smaller than its parts) adds
  // nothing, not the gradient it held from the batch before
  if (train)
    for (auto& layer : ws.grads)
      for (auto& w : layer) w.setZero();
  if (count == 0) return;
  const auto n = static_cast<Eigen::Index>(count);
  const Eigen::Index P = model_.arch.outputs, T = model_.arch.steps;
  ws.inputs.resize(static_cast<size_t>(count));
  for (int64_t b = 0; b < count; ++b) ws.inputs[static_cast<size_t>(b)] = data_.trajectory(rows[b]);
  batchInput(model_, ws.inputs.data(), n, T, ws.input);
  model_.net.forward(ws.input, ws.trace, n);
  ws.dout.resize(n, P);
  const double lambda = o_.lambda;
  std::vector<double> u(static_cast<size_t>(P));
  Eigen::VectorXd gdata(P), gphys;
  if (model_.cvae.latent > 0) {
    cvaePart(rows, n, batch, ws, r, train);
    return;
  }
  if (model_.mixture > 0) {
    // the mixture's negative log-likelihood of the true parameters (no physics term: see the header)
    const Mixture head = model_.mixtureHead();
    const auto D = static_cast<size_t>(head.parameters);
    std::vector<double> target(D), g(static_cast<size_t>(P));
    for (Eigen::Index b = 0; b < n; ++b) {
      const double* a = data_.params(rows[b]);
      for (size_t j = 0; j < D; ++j) target[j] = (a[j] - model_.lower[j]) / (model_.upper[j] - model_.lower[j]);
      const Seq<float> out = ws.trace.output.row(b);
      const double loss = mixtureLoss(head, out.data(), target.data(), g.data());
      r.data += loss, r.total += loss;
      for (Eigen::Index j = 0; j < P; ++j) ws.dout(b, j) = static_cast<float>(g[static_cast<size_t>(j)] / static_cast<double>(batch));
    }
    if (train) model_.net.backward(ws.trace, ws.dout, ws.grads, n);
    return;
  }
  for (Eigen::Index b = 0; b < n; ++b) {
    const double* a = data_.params(rows[b]);
    double d = 0;
    for (Eigen::Index j = 0; j < P; ++j) {
      const auto J = static_cast<size_t>(j);
      u[J] = static_cast<double>(ws.trace.output(b, j));
      const double e = u[J] - (a[J] - model_.lower[J]) / (model_.upper[J] - model_.lower[J]);
      d += e * e;
      gdata(j) = 2 * e;
    }
    double phi = 0, loss = d;
    Eigen::VectorXd g = gdata;
    if (physics) {
      const std::span<const float> target(ws.inputs[static_cast<size_t>(b)], static_cast<size_t>(2 * T));
      if (physicsLoss(*physics_, u, model_.lower, model_.upper, target, o_.length_scale, phi, gphys)) {
        loss = (1 - lambda) * d + lambda * phi;
        g = (1 - lambda) * gdata + lambda * gphys;
        r.physics += phi, ++r.valid;
        if (!train) r.rmse.push_back(o_.length_scale * std::sqrt(phi));
      } else {
        ++r.invalid;  // fall back to the data term (see the header)
      }
    }
    r.data += d, r.total += loss;
    ws.dout.row(b) = (g / static_cast<double>(batch)).cast<float>().transpose();
  }
  if (!train) return;
  model_.net.backward(ws.trace, ws.dout, ws.grads, n);
}

// A CVAE's part (cvae.hpp): the network's features h condition the encoder
// (with the true u) and the decoder (with z = mu + exp(lv / 2) e); the
// negative ELBO's gradient flows back through both into the network.
void Trainer::cvaePart(const int64_t* rows, Eigen::Index n, int64_t batch, Workspace& ws, PartResult& r, bool train) {
  const int Z = model_.cvae.latent, D = static_cast<int>(model_.names.size());
  const Eigen::Index H = model_.arch.outputs;
  const Seq<float>& h = ws.trace.output;
  ws.encIn.resize(n, H + D), ws.decIn.resize(n, H + Z);
  ws.encIn.leftCols(H) = h, ws.decIn.leftCols(H) = h;
  std::vector<double> u(static_cast<size_t>(D)), g(static_cast<size_t>(D));
  for (Eigen::Index b = 0; b < n; ++b) {
    const double* a = data_.params(rows[b]);
    for (int j = 0; j < D; ++j)
      ws.encIn(b, H + j) = static_cast<float>((a[j] - model_.lower[static_cast<size_t>(j)]) /
                                              (model_.upper[static_cast<size_t>(j)] - model_.lower[static_cast<size_t>(j)]));
  }
  model_.encoder.forward(ws.encIn, ws.encTrace, n);
  const Seq<float>& enc = ws.encTrace.output;
  ws.noise.resize(static_cast<size_t>(n * Z));
  for (Eigen::Index b = 0; b < n; ++b) {
    double* e = ws.noise.data() + b * Z;
    for (int j = 0; j < Z; ++j) e[j] = cvaeNoise(o_.seed, train ? epoch_ : 0, rows[b], j);
    cvaeLatent(Z, enc.row(b).data(), e, ws.decIn.row(b).data() + H);
  }
  model_.decoder.forward(ws.decIn, ws.decTrace, n);
  ws.dDec.resize(n, D);
  for (Eigen::Index b = 0; b < n; ++b) {
    for (int j = 0; j < D; ++j) u[static_cast<size_t>(j)] = ws.encIn(b, H + j);
    const CvaeLoss l = cvaeLoss(Z, enc.row(b).data(), D, ws.decTrace.output.row(b).data(), u.data(), g.data());
    r.data += l.reconstruction + l.kl, r.total += l.reconstruction + l.kl;
    for (int j = 0; j < D; ++j) ws.dDec(b, j) = static_cast<float>(g[static_cast<size_t>(j)] / static_cast<double>(batch));
  }
  if (!train) return;
  for (auto* gs : {&ws.encGrads, &ws.decGrads})
    for (auto& layer : *gs)
      for (auto& w : layer) w.setZero();
  model_.decoder.backward(ws.decTrace, ws.dDec, ws.decGrads, n);
  ws.dEnc.resize(n, 2 * Z);
  for (Eigen::Index b = 0; b < n; ++b)
    cvaeEncoderGradient(Z, enc.row(b).data(), ws.noise.data() + b * Z, ws.decTrace.d.row(b).data() + H,
                        1.0 / static_cast<double>(batch), ws.dEnc.row(b).data());
  model_.encoder.backward(ws.encTrace, ws.dEnc, ws.encGrads, n);
  ws.dFeatures = ws.decTrace.d.leftCols(H) + ws.encTrace.d.leftCols(H);
  model_.net.backward(ws.trace, ws.dFeatures, ws.grads, n);
  // the halves' gradients after the network's, as SurrogateModel::zeroGradients lays them out
  size_t at = model_.net.size();
  for (auto* gs : {&ws.encGrads, &ws.decGrads})
    for (auto& layer : *gs) {
      for (size_t j = 0; j < layer.size(); ++j) ws.grads[at][j] = layer[j];
      ++at;
    }
}

void Trainer::runBatch(const int64_t* rows, int64_t count, PartResult& total) {
  const int W = pool_.size(), P = o_.parts(), first = ranks().rank() * W;
  std::vector<PartResult> parts(static_cast<size_t>(W));
  pool_.run([&](int k) {
    const int64_t b = count * (first + k) / P, e = count * (first + k + 1) / P;
    part(rows + b, e - b, count, *ws_[static_cast<size_t>(k)], parts[static_cast<size_t>(k)], true,
         o_.lambda > 0);
  });
  PartResult sum;
  auto& g = ws_[0]->grads;  // the sum in part order
  if (ranks().size() == 1) {
    for (const auto& p : parts) sum.add(p);
    for (int k = 1; k < W; ++k)
      for (size_t l = 0; l < g.size(); ++l)
        for (size_t j = 0; j < g[l].size(); ++j) g[l][j] += ws_[static_cast<size_t>(k)]->grads[l][j];
  } else {
    gatherParts(parts, true, sum);
  }
  bool finite = std::isfinite(sum.total);
  std::vector<const Seq<float>*> gp;
  for (const auto& layer : g)
    for (const auto& w : layer) finite = finite && w.allFinite(), gp.push_back(&w);
  if (!finite) throw TrainingDiverged("the loss or its gradient is not finite");
  adam_.step(model_.allWeights(), gp);
  total.add(sum);
}

// Every rank's parts, in part order: their results summed into `sum` and,
// when training, their gradients into ws_[0]'s (part 0's, then 1's, ...:
// the additions one process makes). A part travels as its five counts, its
// RMSE values (validation; at most kMostRmse) and its gradient's floats.
void Trainer::gatherParts(const std::vector<PartResult>& parts, bool gradients, PartResult& sum) {
  constexpr size_t kMostRmse = 256;  // a validation chunk's samples
  size_t floats = 0;
  if (gradients)
    for (const auto& layer : ws_[0]->grads)
      for (const auto& w : layer) floats += static_cast<size_t>(w.size());
  const size_t head = 6 + kMostRmse, record = head * sizeof(double) + floats * sizeof(float);
  const size_t W = parts.size(), R = static_cast<size_t>(ranks().size());
  std::vector<char> mine(W * record), all(R * W * record);
  for (size_t k = 0; k < W; ++k) {
    const PartResult& p = parts[k];
    if (p.rmse.size() > kMostRmse) throw std::logic_error("a part holds more RMSE values than a record");
    double h[head] = {p.data, p.physics, p.total, double(p.valid), double(p.invalid), double(p.rmse.size())};
    std::copy(p.rmse.begin(), p.rmse.end(), h + 6);
    char* at = mine.data() + k * record;
    std::memcpy(at, h, sizeof h);
    at += sizeof h;
    if (!gradients) continue;
    for (const auto& layer : ws_[k]->grads)
      for (const auto& w : layer) {
        std::memcpy(at, w.data(), static_cast<size_t>(w.size()) * sizeof(float));
        at += static_cast<size_t>(w.size()) * sizeof(float);
      }
  }
  // Training: the ranks line up first, so that the gather's own time (the
  // transfer) is told apart from the wait for the slowest rank's parts.
  const auto t0 = std::chrono::steady_clock::now();
  if (gradients) ranks().all(true);
  const auto t1 = std::chrono::steady_clock::now();
  ranks().allGather(mine.data(), mine.size(), all.data());
  if (gradients) {
    using seconds = std::chrono::duration<double>;
    exchange_wait_s_ += seconds(t1 - t0).count();
    exchange_s_ += seconds(std::chrono::steady_clock::now() - t1).count();
    exchange_bytes_ += static_cast<double>(mine.size());
  }
  auto& g = ws_[0]->grads;
  for (size_t q = 0; q < R * W; ++q) {
    const char* at = all.data() + q * record;
    double h[head];
    std::memcpy(h, at, sizeof h);
    at += sizeof h;
    PartResult p;
    p.data = h[0], p.physics = h[1], p.total = h[2];
    p.valid = static_cast<int64_t>(h[3]), p.invalid = static_cast<int64_t>(h[4]);
    p.rmse.assign(h + 6, h + 6 + static_cast<size_t>(h[5]));
    sum.add(p);
    if (!gradients) continue;
    for (auto& layer : g)
      for (auto& w : layer) {
        const auto n = w.size();
        if (q == 0) {
          std::memcpy(w.data(), at, static_cast<size_t>(n) * sizeof(float));
        } else {
          for (Eigen::Index j = 0; j < n; ++j) {
            float v;
            std::memcpy(&v, at + static_cast<size_t>(j) * sizeof(float), sizeof v);
            w.data()[j] += v;
          }
        }
        at += static_cast<size_t>(n) * sizeof(float);
      }
  }
}

EpochStats Trainer::trainEpoch(const std::function<void(int64_t, int64_t)>& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  EpochStats s;
  s.epoch = epochsDone() + 1;
  epoch_ = s.epoch;
  s.learning_rate = o_.adam.learning_rate * std::pow(o_.lr_decay, s.epoch - 1);
  adam_.setLearningRate(s.learning_rate);
  std::vector<int64_t> order = train_;
  shuffle(order, o_.seed, kEpochStream + static_cast<uint64_t>(s.epoch));
  const auto N = static_cast<int64_t>(order.size()), B = static_cast<int64_t>(o_.batch);
  PartResult sum;
  exchange_s_ = exchange_wait_s_ = exchange_bytes_ = 0;
  for (int64_t b = 0; b < N; b += B) {
    try {
      runBatch(order.data() + b, std::min(B, N - b), sum);
    } catch (const TrainingDiverged& e) {
      throw TrainingDiverged("epoch " + std::to_string(s.epoch) + ", batch " + std::to_string(b / B + 1) + ": " +
                             e.what());
    }
    if (progress) progress(std::min(b + B, N), N);
  }
  const auto t1 = std::chrono::steady_clock::now();
  s.data = sum.data / static_cast<double>(N);
  s.total = sum.total / static_cast<double>(N);
  s.physics = sum.valid ? sum.physics / static_cast<double>(sum.valid) : 0.0;
  s.invalid = sum.invalid;
  s.train_s = std::chrono::duration<double>(t1 - t0).count();
  s.samples_per_s = static_cast<double>(N) / s.train_s;
  s.exchange_s = exchange_s_, s.exchange_wait_s = exchange_wait_s_, s.exchange_bytes = exchange_bytes_;
  validate(s);
  s.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  history_.push_back(s);
  return s;
}

void Trainer::validate(EpochStats& s) {
  const int W = pool_.size(), P = o_.parts(), first = ranks().rank() * W;
  auto evaluate = [&](const int64_t* rows, int64_t count, bool physics, PartResult& total) {
    constexpr int64_t kChunk = 256;
    for (int64_t c = 0; c < count; c += kChunk) {
      const int64_t m = std::min(kChunk, count - c);
      std::vector<PartResult> parts(static_cast<size_t>(W));
      pool_.run([&](int k) {
        const int64_t b = m * (first + k) / P, e = m * (first + k + 1) / P;
        part(rows + c + b, e - b, m, *ws_[static_cast<size_t>(k)], parts[static_cast<size_t>(k)], false, physics);
      });
      if (ranks().size() == 1) {
        for (const auto& p : parts) total.add(p);
      } else {
        gatherParts(parts, false, total);
      }
    }
  };
  PartResult all, subset;
  evaluate(val_.data(), static_cast<int64_t>(val_.size()), false, all);
  const int64_t R = std::min<int64_t>(o_.rmse_samples, static_cast<int64_t>(val_.size()));
  if (physics_ && R > 0) evaluate(val_.data(), R, true, subset);
  s.val_data = val_.empty() ? 0.0 : all.data / static_cast<double>(val_.size());
  s.val_physics = subset.valid ? subset.physics / static_cast<double>(subset.valid) : 0.0;
  s.val_total = (1 - o_.lambda) * s.val_data + o_.lambda * s.val_physics;
  s.val_invalid = subset.invalid;
  double m2 = 0;
  for (const double r : subset.rmse) m2 += r;
  s.val_rmse_mm = subset.rmse.empty() ? 0.0 : m2 / static_cast<double>(subset.rmse.size());
  s.val_rmse_median_mm = median(subset.rmse);
}

}  // namespace mechsynth::surrogate
