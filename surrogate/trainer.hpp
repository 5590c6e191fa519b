// Training the inverse network (the paper's section 4):
//   L = (1 - lambda) L_data + lambda L_physics,
//   L_data    = mean_i sum_j (a_ij - u_ij)^2            (normalised parameters)
//   L_physics = mean_i mean_k |E_ik - Ehat_ik|^2 / s^2   (s: length scale, mm)
// with Adam on mini-batches. Each batch is cut into one part per worker
// (ranks x threads: under MPI each rank computes its threads' parts); every
// part is a batched forward and backward pass (and, for lambda > 0, one
// simulation per sample through the PhysicsTerm), and the parts' gradients
// are summed in part order on every rank, after an allgather of the parts:
// the weights are bit for bit those of one process with the same number of
// parts, whatever the ranks and threads that make them.
//
// A predicted set the physics term cannot simulate (singular) falls back to
// the data term for that sample, L_i = L_data,i, which pulls it toward the
// true, valid set; such predictions are counted per epoch.
// lambda = 0 never calls the simulator in the loss; the validation
// trajectory RMSE (a metric, on a fixed subset) always does.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "mechsynth/common/ranks.hpp"
#include "mechsynth/surrogate/adam.hpp"
#include "mechsynth/surrogate/model_file.hpp"
#include "mechsynth/surrogate/physics_term.hpp"
#include "mechsynth/surrogate/training_data.hpp"
#include "mechsynth/common/worker_pool.hpp"

namespace mechsynth::surrogate {

struct TrainOptions {
  double lambda = 0.3;
  int epochs = 10, batch = 64, threads = 1;
  AdamOptions adam;
  double lr_decay = 1.0;  ///< learning rate of epoch e: lr * lr_decay^e
  uint64_t seed = 1;
  double validation_fraction = 0.1;
  int rmse_samples = 256;      ///< the fixed validation subset for the trajectory RMSE
  double length_scale = 40.0;  ///< s in L_physics, mm
  const common::Ranks* ranks = nullptr;  ///< the processes sharing every batch (null: this one alone)
  /// The batch's parts: ranks x threads.
  int parts() const { return (ranks ? ranks->size() : 1) * threads; }
  /// The options that fix the result, one line (printed with every run and
  /// kept in checkpoints: a resume must match it).
  std::string describe() const;
  /// Whether the options make sense (lambda in [0, 1], positive epochs,
  /// batch and threads, a validation share in [0, 1), valid Adam options);
  /// why not in *why.
  bool isValid(std::string* why) const;
};

struct EpochStats {
  int epoch = 0;  ///< 1-based
  double data = 0, physics = 0, total = 0;  ///< training means over the epoch
  int64_t invalid = 0;                      ///< training predictions the physics term rejected
  double val_data = 0, val_physics = 0, val_total = 0;
  double val_rmse_mm = 0, val_rmse_median_mm = 0;  ///< on the fixed subset, over valid predictions
  int64_t val_invalid = 0;                         ///< invalid predictions in that subset
  double train_s = 0, wall_s = 0, samples_per_s = 0, learning_rate = 0;
  /// Under MPI: the time of the training steps' gathers (the transfer), the
  /// time the ranks waited before them for the slowest rank's parts, and the
  /// bytes each rank sent.
  double exchange_s = 0, exchange_wait_s = 0, exchange_bytes = 0;
};

/// Thrown when a loss turns NaN or Inf; the last checkpoint stays the good one.
struct TrainingDiverged : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class Trainer {
 public:
  /// `physics` may be null only for lambda = 0 with rmse_samples = 0.
  Trainer(SurrogateModel& model, const TrainingData& data, const PhysicsTerm* physics, TrainOptions options);
  ~Trainer();
  /// Fresh weights from the seed and the input normalisation from the training split.
  void initialise();
  /// A warm start: the weights and input normalisation of a trained network of
  /// the same shape and parameters, with a fresh optimiser (fine-tuning, or a
  /// second schedule after the first). `tag` (e.g. the file's hash) joins the
  /// run's identity, so a resume must start from the same network.
  void initialiseFrom(SurrogateModel start, const std::string& tag);
  /// One epoch; progress(done, total) after every batch.
  EpochStats trainEpoch(const std::function<void(int64_t, int64_t)>& progress = {});
  /// Validation losses and RMSE of the current weights (filled into s).
  void validate(EpochStats& s);
  int epochsDone() const { return static_cast<int>(history_.size()); }
  const std::vector<EpochStats>& history() const { return history_; }
  int64_t trainingSize() const { return static_cast<int64_t>(train_.size()); }
  int64_t validationSize() const { return static_cast<int64_t>(val_.size()); }

  /// Everything a resume needs (model, optimiser, history, options), checksummed.
  std::string checkpoint() const;
  /// Throws std::runtime_error if the bytes are corrupt or were made with other options or data.
  void restore(const std::string& bytes, const std::string& name);

 private:
  struct Workspace;
  struct PartResult;
  void runBatch(const int64_t* rows, int64_t count, PartResult& total);
  void gatherParts(const std::vector<PartResult>& parts, bool gradients, PartResult& sum);
  double exchange_s_ = 0, exchange_wait_s_ = 0, exchange_bytes_ = 0;  // this epoch's training gathers
  const common::Ranks& ranks() const { return o_.ranks ? *o_.ranks : common::loneProcess(); }
  void part(const int64_t* rows, int64_t count, int64_t batch, Workspace& ws, PartResult& r, bool train, bool physics);
  void cvaePart(const int64_t* rows, Eigen::Index n, int64_t batch, Workspace& ws, PartResult& r, bool train);
  int epoch_ = 0;  ///< the epoch being trained (0: validation), which fixes a CVAE's noise
  std::string identity() const;

  SurrogateModel& model_;
  const TrainingData& data_;
  const PhysicsTerm* physics_;
  TrainOptions o_;
  Adam<float> adam_;
  common::WorkerPool pool_;
  std::vector<std::unique_ptr<Workspace>> ws_;
  std::vector<int64_t> train_, val_;
  std::vector<EpochStats> history_;
  uint64_t data_hash_ = 0;  ///< of every row's parameters (identity())
  std::string start_tag_;   ///< the warm start's tag (identity()); empty: fresh weights
};

/// The network's input for n trajectories (steps x 2 floats each, physical
/// units): normalised and interleaved as a batch (layer.hpp).
void batchInput(const SurrogateModel& m, const float* const* trajectories, Eigen::Index n, Eigen::Index steps,
                Seq<float>& input);
/// Predicted parameters (physical units) of one trajectory: a mixture's most
/// probable component, a CVAE's decoding of the prior's mode.
std::vector<double> predict(const SurrogateModel& m, const float* trajectory);
/// Every candidate, most probable first: a regression's one, a mixture's K
/// means, a CVAE's K decoded latent points (the prior's mode first).
std::vector<std::vector<double>> predictCandidates(const SurrogateModel& m, const float* trajectory);

}  // namespace mechsynth::surrogate
