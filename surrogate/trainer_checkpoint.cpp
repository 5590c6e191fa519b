// A training's checkpoint: the network, the optimiser's moments and the
// epochs so far, with the run's identity (options and data) and a checksum,
// so that a resumed run continues only the run that wrote it.
#include <cstring>
#include <sstream>
#include <string>

#include "mechsynth/common/errors.hpp"
#include "mechsynth/common/byte_codec.hpp"
#include "mechsynth/surrogate/trainer.hpp"

namespace mechsynth::surrogate {

namespace {

// Format 2: sealed by the codec's XXH3-64, the data's hash XXH3 too.
constexpr char kCheckpointMagic[8] = {'M', 'S', 'C', 'K', 'P', 'T', 0, 2};

using common::ByteReader;
using common::ByteWriter;

// An array's shape, then its floats.
void putArray(ByteWriter& w, const Seq<float>& a) {
  w.value<int64_t>(a.rows()), w.value<int64_t>(a.cols());
  w.values(a.data(), static_cast<size_t>(a.size()));
}
Seq<float> getArray(ByteReader& r) {
  const auto rows = r.value<int64_t>(), cols = r.value<int64_t>();
  if (rows < 0 || cols < 0 || rows > (1 << 24) || cols > (1 << 24)) r.fail("corrupt array shape");
  Seq<float> a(rows, cols);
  r.values(a.data(), static_cast<size_t>(rows * cols));
  return a;
}

}  // namespace

std::string Trainer::identity() const {
  std::ostringstream os;
  os << o_.describe() << " | data " << data_.size() << " sets, hash " << std::hex << data_hash_;
  if (model_.mixture > 0) os << " | mixture " << std::dec << model_.mixture << " components, -log p data term";
  if (!start_tag_.empty()) os << " | start " << start_tag_;
  return os.str();
}

namespace {
constexpr int kStatsFields = 16;
void putStats(ByteWriter& w, const EpochStats& s) {
  const double v[kStatsFields] = {double(s.epoch), s.data, s.physics, s.total, double(s.invalid), s.val_data,
                                  s.val_physics, s.val_total, s.val_rmse_mm, s.val_rmse_median_mm,
                                  double(s.val_invalid), s.train_s, s.wall_s, s.samples_per_s, s.learning_rate, 0.0};
  for (double x : v) w.value(x);
}
EpochStats getStats(ByteReader& r) {
  double v[kStatsFields];
  for (double& x : v) x = r.value<double>();
  EpochStats s;
  s.epoch = static_cast<int>(v[0]), s.data = v[1], s.physics = v[2], s.total = v[3];
  s.invalid = static_cast<int64_t>(v[4]), s.val_data = v[5], s.val_physics = v[6], s.val_total = v[7];
  s.val_rmse_mm = v[8], s.val_rmse_median_mm = v[9], s.val_invalid = static_cast<int64_t>(v[10]);
  s.train_s = v[11], s.wall_s = v[12], s.samples_per_s = v[13], s.learning_rate = v[14];
  return s;
}
}  // namespace

std::string Trainer::checkpoint() const {
  ByteWriter w;
  w.string(std::string(kCheckpointMagic, 8));
  w.string(identity());
  w.string(encodeModel(model_));
  w.value<int64_t>(adam_.steps());
  w.value<uint64_t>(adam_.moments1().size());
  for (size_t k = 0; k < adam_.moments1().size(); ++k) putArray(w, adam_.moments1()[k]), putArray(w, adam_.moments2()[k]);
  w.value<uint64_t>(history_.size());
  for (const auto& s : history_) putStats(w, s);
  return std::move(w).sealed();
}

void Trainer::restore(const std::string& b, const std::string& name) {
  if (b.size() < 16) throw common::FileError(name + ": not a mechsynth checkpoint (too short)");
  ByteReader r(b, 0, b.size() - 8, name);
  const std::string magic = r.string();
  if (magic.size() == 8 && magic.compare(0, 7, kCheckpointMagic, 7) == 0 && magic != std::string(kCheckpointMagic, 8))
    throw common::FileError(name + ": a checkpoint of an earlier mechsynth (format " + std::to_string(magic[7]) +
                            "); train again without --resume");
  if (magic != std::string(kCheckpointMagic, 8)) throw common::FileError(name + ": not a mechsynth checkpoint");
  if (!common::sealIntact(b)) throw common::FileError(name + ": truncated or corrupt (checksum mismatch)");
  const std::string id = r.string();
  if (id != identity())
    throw common::FileError(name + ": made with other options or data\n  checkpoint: " + id + "\n  this run:   " +
                             identity());
  SurrogateModel m = decodeModel(r.string(), name);
  if (m.parameterCount() != model_.parameterCount() || m.names != model_.names)
    throw common::FileError(name + ": the checkpoint's network differs from this run's");
  const auto steps = r.value<int64_t>();
  const auto arrays = r.value<uint64_t>();
  Adam<float> adam(o_.adam);
  for (uint64_t k = 0; k < arrays; ++k) adam.moments1().push_back(getArray(r)), adam.moments2().push_back(getArray(r));
  adam.setSteps(steps);
  const auto epochs = r.value<uint64_t>();
  std::vector<EpochStats> history;
  for (uint64_t k = 0; k < epochs; ++k) history.push_back(getStats(r));
  if (!r.atEnd()) throw common::FileError(name + ": trailing bytes");
  model_ = std::move(m);
  adam_ = std::move(adam);
  history_ = std::move(history);
}

}  // namespace mechsynth::surrogate
