// The trainer on small sets of the reference four-bar: a resumed run equals
// an uninterrupted one bit for bit; invalid predictions fall back to the
// data term and are counted; lambda = 0 never calls the simulator; the
// epoch's numbers obey eq. 7; a NaN stops the run naming epoch and batch.
#include <doctest/doctest.h>

#include <atomic>
#include <cmath>
#include <limits>
#include <random>

#include "mechsynth/surrogate/trainer.hpp"
#include "mechsynth/synth/reference/paper_case.hpp"
#include "mechsynth/synth/synthesis/simulator_physics.hpp"

using namespace mechsynth;

namespace {

surrogate::MemoryTrainingData fourBarSets(int n, uint64_t seed) {
  const multibody::Model model = synth::paperFourBar();
  multibody::Simulator sim(model, {});
  std::mt19937_64 rng(seed);
  surrogate::MemoryTrainingData data(2 * synth::kPaperSamples, 6);
  std::vector<float> t(2 * synth::kPaperSamples);
  for (const auto& p : synth::sampleValidPaperSets(rng, n)) {
    const auto r = sim.run(p);
    REQUIRE(r.summary.ok());
    for (int k = 0; k < synth::kPaperSamples; ++k)
      t[2 * k] = static_cast<float>(r.points(k, 0)), t[2 * k + 1] = static_cast<float>(r.points(k, 1));
    data.add(t.data(), p.data());
  }
  return data;
}

surrogate::SurrogateModel paperModel() {
  surrogate::SurrogateModel m;
  m.names = {"xA", "yA", "xB", "yB", "xO2", "yO2"};
  m.lower.assign(synth::kPaperLower.begin(), synth::kPaperLower.end());
  m.upper.assign(synth::kPaperUpper.begin(), synth::kPaperUpper.end());
  return m;
}

surrogate::TrainOptions smallRun(double lambda) {
  surrogate::TrainOptions o;
  o.lambda = lambda, o.batch = 16, o.threads = 2, o.seed = 11, o.rmse_samples = 8, o.validation_fraction = 0.2;
  return o;
}

bool sameWeights(surrogate::SurrogateModel& a, surrogate::SurrogateModel& b) {
  const auto wa = a.net.weights(), wb = b.net.weights();
  for (size_t k = 0; k < wa.size(); ++k)
    if (std::memcmp(wa[k]->data(), wb[k]->data(), static_cast<size_t>(wa[k]->size()) * sizeof(float)) != 0) return false;
  return true;
}

/// Every prediction singular, and counts its calls.
struct RejectingPhysics final : surrogate::PhysicsTerm {
  mutable std::atomic<long> calls{0};
  using surrogate::PhysicsTerm::evaluate;
  void evaluate(std::span<const double>, surrogate::PhysicsEvaluation& e) const override {
    ++calls;
    e.valid = false;
    e.reason = "rejected by the test";
  }
};

}  // namespace

TEST_CASE("stop after epoch 2, resume from the checkpoint: the same weights as 3 epochs straight (bit for bit)") {
  const auto data = fourBarSets(80, 3);
  const multibody::Model model = synth::paperFourBar();
  multibody::SimulatorOptions so;
  so.rtol = 1e-6;
  const synth::SimulatorPhysics physics(model, so);

  auto straight = paperModel();
  surrogate::Trainer a(straight, data, &physics, smallRun(0.3));
  a.initialise();
  for (int e = 0; e < 3; ++e) a.trainEpoch();

  std::string saved;
  {
    auto first = paperModel();
    surrogate::Trainer b(first, data, &physics, smallRun(0.3));
    b.initialise();
    b.trainEpoch(), b.trainEpoch();
    saved = b.checkpoint();
  }
  auto resumed = paperModel();
  surrogate::Trainer c(resumed, data, &physics, smallRun(0.3));
  c.restore(saved, "test checkpoint");
  CHECK(c.epochsDone() == 2);
  c.trainEpoch();
  CHECK(sameWeights(straight, resumed));
  CHECK(a.history().back().total == c.history().back().total);
  CHECK(a.history().back().val_rmse_mm == c.history().back().val_rmse_mm);

  // a checkpoint of another run, or a damaged one, is refused with a reason
  auto other = paperModel();
  auto opt = smallRun(0.3);
  opt.batch = 32;
  surrogate::Trainer d(other, data, &physics, opt);
  CHECK_THROWS_WITH_AS(d.restore(saved, "ck"), doctest::Contains("made with other options or data"), std::runtime_error);
  std::string broken = saved;
  broken[broken.size() / 2] ^= 1;
  CHECK_THROWS_WITH_AS(c.restore(broken, "ck"), doctest::Contains("checksum"), std::runtime_error);
  CHECK_THROWS_WITH_AS(c.restore(saved.substr(0, 100), "ck"), doctest::Contains("ck:"), std::runtime_error);
}

TEST_CASE("an epoch's numbers: total = (1 - lambda) data + lambda physics when every prediction is valid") {
  const auto data = fourBarSets(64, 4);
  const multibody::Model model = synth::paperFourBar();
  const synth::SimulatorPhysics physics(model, {});
  auto m = paperModel();
  auto o = smallRun(0.3);
  o.validation_fraction = 0.25;
  surrogate::Trainer t(m, data, &physics, o);
  t.initialise();
  CHECK(t.trainingSize() == 48);
  CHECK(t.validationSize() == 16);
  const auto s = t.trainEpoch();
  CHECK(s.data > 0);
  CHECK(s.physics > 0);
  if (s.invalid == 0) CHECK(s.total == doctest::Approx(0.7 * s.data + 0.3 * s.physics).epsilon(1e-12));
  // the RMSE is the physics term in mm: s sqrt(L_phys) per sample, so
  // mean RMSE <= s sqrt(mean L_phys) (Jensen), with equality only if all are equal
  CHECK(s.val_rmse_mm > 0);
  CHECK(s.val_rmse_mm <= 40.0 * std::sqrt(s.val_physics) * (1 + 1e-12));
  CHECK(s.val_rmse_median_mm > 0);
}

TEST_CASE("singular predictions fall back to the data term and are counted, lambda = 0 never simulates") {
  const auto data = fourBarSets(48, 5);
  RejectingPhysics reject;
  auto o = smallRun(0.3);
  o.rmse_samples = 0;
  auto withPhysics = paperModel();
  surrogate::Trainer a(withPhysics, data, &reject, o);
  a.initialise();
  const auto s = a.trainEpoch();
  CHECK(s.invalid == a.trainingSize());
  CHECK(reject.calls == a.trainingSize());
  CHECK(s.total == s.data);  // every sample fell back to its data term

  reject.calls = 0;
  o.lambda = 0.0;
  auto dataOnly = paperModel();
  surrogate::Trainer b(dataOnly, data, &reject, o);
  b.initialise();
  const auto s0 = b.trainEpoch();
  CHECK(reject.calls == 0);
  CHECK(s0.invalid == 0);
  // the fallback's gradient is exactly the data term's: the same weights
  CHECK(sameWeights(withPhysics, dataOnly));
}

TEST_CASE("a loss turning NaN or Inf stops the run naming the epoch and the batch") {
  const auto data = fourBarSets(40, 6);
  auto m = paperModel();
  auto o = smallRun(0.0);
  o.rmse_samples = 0, o.validation_fraction = 0;
  o.adam.learning_rate = 1e30;  // the first step throws the weights to ~1e30: the next loss overflows
  surrogate::Trainer t(m, data, nullptr, o);
  t.initialise();
  CHECK_THROWS_WITH_AS(t.trainEpoch(), doctest::Contains("epoch 1, batch 2: the loss or its gradient is not finite"),
                       surrogate::TrainingDiverged);
  CHECK(t.epochsDone() == 0);
}

// A batch smaller than its parts leaves a part empty; that part must add
// nothing, not the gradient it held from the batch before. 41 sets in
// batches of 2 on 2 threads: the last batch's one sample goes to part 1,
// part 0 is empty. Plain SGD, so the weights follow the gradients linearly:
// 1 and 2 threads differ only by rounding, a stale gradient by a whole step.
TEST_CASE("an empty part of a batch adds no gradient: 1 and 2 threads agree when the last batch has one sample") {
  const auto data = fourBarSets(41, 8);
  auto run = [&](int threads) {
    auto m = paperModel();
    surrogate::TrainOptions o;
    o.lambda = 0, o.batch = 2, o.threads = threads, o.seed = 5, o.rmse_samples = 0, o.validation_fraction = 0;
    o.adam.sgd = true, o.adam.momentum = 0, o.adam.learning_rate = 0.05;
    surrogate::Trainer t(m, data, nullptr, o);
    t.initialise();
    t.trainEpoch();
    std::vector<float> w;
    for (const auto* a : m.net.weights()) w.insert(w.end(), a->data(), a->data() + a->size());
    return w;
  };
  const std::vector<float> one = run(1), two = run(2);
  REQUIRE(one.size() == two.size());
  double most = 0, scale = 0;
  for (size_t k = 0; k < one.size(); ++k)
    most = std::max(most, static_cast<double>(std::abs(one[k] - two[k]))), scale = std::max(scale, static_cast<double>(std::abs(one[k])));
  MESSAGE("largest weight difference, 1 vs 2 threads: " << most << " (largest weight " << scale << ")");
  CHECK(most < 1e-5);
}
