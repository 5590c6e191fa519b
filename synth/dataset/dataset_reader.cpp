#include <algorithm>
#include <cstdio>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "mechsynth/common/byte_codec.hpp"
#include "mechsynth/common/checksum.hpp"
#include "mechsynth/synth/dataset/dataset.hpp"

namespace mechsynth::synth {

namespace fs = std::filesystem;

namespace {

// A folder's model hash in an earlier mechsynth's form: FNV-1a, so marked.
const std::string kLegacyHash = "fnv1a64:";

// A fault of folder f: throws std::invalid_argument "'f'" + why.
using Fail = std::function<void(const std::string& why)>;

// What a folder's meta.json says of its data.
struct FolderMeta {
  nlohmann::json json;
  std::vector<std::string> names;
  std::vector<double> lower, upper;
  std::string hash, model_file;
  int64_t nt = 0, width = 0, valid = 0;
};

FolderMeta readMeta(const fs::path& d, const Fail& fail) {
  std::ifstream in(d / "meta.json");
  if (!in) fail(" is not a finished dataset (no meta.json)");
  FolderMeta m;
  try {
    in >> m.json;
    for (const auto& p : m.json.at("parameters")) {
      m.names.push_back(p.at("name"));
      m.lower.push_back(p.at("lower")), m.upper.push_back(p.at("upper"));
    }
    // an earlier mechsynth's folders name their model by FNV-1a
    const auto& model = m.json.at("model");
    m.hash = model.contains("xxh3") ? model.at("xxh3").get<std::string>()
                                    : kLegacyHash + model.at("fnv1a64").get<std::string>();
    m.model_file = m.json.at("model").at("file");
    m.nt = static_cast<int64_t>(m.json.at("times").size());
    m.width = 2 * static_cast<int64_t>(m.json.at("outputs").size());
    const auto& counts = m.json.at("counts");
    m.valid = counts.at("valid");
    int64_t singular = 0;
    for (const auto& [cause, n] : counts.at("singular_by_cause").items()) singular += n.get<int64_t>();
    if (m.valid < 0 || singular != counts.at("singular").get<int64_t>() ||
        counts.at("requested").get<int64_t>() != m.valid + singular)
      fail("/meta.json: its counts do not add up (requested = valid + singular, singular = the sum of its causes)");
  } catch (const nlohmann::json::exception& e) {
    fail("/meta.json is damaged or not a dataset's: " + std::string(e.what()));
  }
  return m;
}

// The arrays' types and shapes are what meta.json says: N x P, N x T x (2 outputs), N.
void checkShapes(const common::NpyArray& params, const common::NpyArray& trajectories, const common::NpyArray& index,
                 const FolderMeta& m, const Fail& fail) {
  if (params.rows() != trajectories.rows() || params.rows() != index.rows() ||
      params.type() != common::NpyType::Float64 || trajectories.type() != common::NpyType::Float32 ||
      index.type() != common::NpyType::Int64)
    fail(": the arrays do not match");
  const auto& ts = trajectories.shape();
  if (params.shape().size() != 2 || params.shape()[1] != static_cast<int64_t>(m.names.size()))
    fail("/params.npy: not sets x " + std::to_string(m.names.size()) + " parameters");
  if (ts.size() != 3 || ts[1] != m.nt || ts[2] != m.width)
    fail("/trajectories.npy: not sets x " + std::to_string(m.nt) + " instants x " + std::to_string(m.width) +
         " coordinates, as meta.json says");
  if (index.shape().size() != 1) fail("/index.npy: not one index per set");
  if (params.rows() != m.valid)
    fail(": the arrays hold " + std::to_string(params.rows()) + " sets, meta.json counts " + std::to_string(m.valid) +
         " valid ones");
}

// A NaN or infinity would reach the loss as a diverged training: refuse it here, by row.
void checkFinite(const common::NpyArray& params, const common::NpyArray& trajectories, const common::NpyArray& index,
                 const Fail& fail) {
  const double* pv = params.data<double>();
  const float* tv = trajectories.data<float>();
  for (int64_t i = 0; i < params.rows(); ++i) {
    bool finite = true;
    for (int64_t k = 0; k < params.rowSize(); ++k) finite &= std::isfinite(pv[i * params.rowSize() + k]);
    for (int64_t k = 0; k < trajectories.rowSize(); ++k) finite &= std::isfinite(tv[i * trajectories.rowSize() + k]);
    if (!finite)
      fail(": row " + std::to_string(i) + " (set " + std::to_string(index.data<int64_t>()[i]) +
           ") holds a value that is not finite");
  }
}

// The file is the one the job wrote: its size always, its checksum on a full check.
void checkFile(const char* name, const common::NpyArray& array, const nlohmann::json& meta, DatasetCheck check,
               const Fail& fail) {
  // data_xxh3: of the bytes after the header, whose fields are checked
  // above (written so since the join hashes as it writes); xxh3: of the
  // whole file (folders written before)
  std::string sum;
  uint64_t bytes = 0;
  bool wholeFile = false;
  try {
    const auto& entry = meta["checksums"].at(name);
    bytes = entry.at("bytes");
    wholeFile = !entry.contains("data_xxh3");
    sum = entry.at(wholeFile ? "xxh3" : "data_xxh3");
    const uint64_t header = wholeFile ? array.headerBytes() : entry.at("header_bytes").get<uint64_t>();
    if (header != array.headerBytes())
      fail("/" + std::string(name) + " has a header of " + std::to_string(array.headerBytes()) +
           " bytes, meta.json says " + std::to_string(header));
  } catch (const nlohmann::json::exception& e) {
    fail("/meta.json: no checksum of " + std::string(name));
  }
  if (array.file().size() != bytes)
    fail("/" + std::string(name) + " holds " + std::to_string(array.file().size()) + " bytes, meta.json says " +
         std::to_string(bytes));
  if (check == DatasetCheck::Full && common::xxh3Hex(wholeFile ? array.file() : array.payload()) != sum)
    fail("/" + std::string(name) + " does not match its checksum in meta.json (damaged or changed since written)");
}

}  // namespace

DatasetReader::DatasetReader(const std::vector<std::string>& folders, DatasetCheck check) {
  if (folders.empty()) throw std::invalid_argument("no dataset folder given");
  for (size_t a = 0; a < folders.size(); ++a)
    for (size_t b = 0; b < a; ++b) {
      std::error_code ec;
      if (fs::equivalent(folders[a], folders[b], ec))
        throw std::invalid_argument("'" + folders[a] + "' is given twice: its sets would be read twice, and the "
                                    "validation sets would be among the training sets");
    }
  for (const auto& f : folders) addFolder(f, folders[0], check);
  gatherFirstOutput();
  requireDisjoint();
}

void DatasetReader::addFolder(const std::string& f, const std::string& first, DatasetCheck check) {
  const fs::path d(f);
  const Fail fail = [&](const std::string& why) { throw std::invalid_argument("'" + f + "'" + why); };
  const FolderMeta m = readMeta(d, fail);
  if (parts_.empty()) {
    names_ = m.names, lower_ = m.lower, upper_ = m.upper;
    model_file_ = m.model_file;
    model_hash_ = m.hash;
  } else if (m.names != names_) {
    fail(" has other parameters than '" + first + "'");
  } else if (m.hash != model_hash_) {
    fail(" was made from another linkage file than '" + first + "'");
  }
  Part part = [&] {
    try {
      return Part{common::NpyArray((d / "params.npy").string()), common::NpyArray((d / "trajectories.npy").string()),
                  common::NpyArray((d / "index.npy").string()), size_};
    } catch (const std::runtime_error& e) {
      throw std::invalid_argument(e.what());
    }
  }();
  checkShapes(part.params, part.trajectories, part.index, m, fail);
  checkFinite(part.params, part.trajectories, part.index, fail);
  if (m.json.contains("checksums")) {
    checkFile("params.npy", part.params, m.json, check, fail);
    checkFile("trajectories.npy", part.trajectories, m.json, check, fail);
    checkFile("index.npy", part.index, m.json, check, fail);
  }
  if (parts_.empty()) {
    params_ = static_cast<int>(part.params.rowSize());
    row_ = part.trajectories.rowSize();
    width_ = m.width;
  } else if (part.params.rowSize() != params_ || part.trajectories.rowSize() != row_) {
    fail(": other array shapes than '" + first + "'");
  }
  size_ += part.params.rows();
  parts_.push_back(std::move(part));
}

// Training and synthesis fit the first output point: of a dataset that
// stores several, its x, y are gathered once into one compact array.
void DatasetReader::gatherFirstOutput() {
  traj_ = width_ > 0 ? row_ / width_ * 2 : row_;
  if (width_ <= 2) return;
  first_output_.resize(static_cast<size_t>(size_ * traj_));
  for (const auto& p : parts_)
    for (int64_t l = 0; l < p.params.rows(); ++l) {
      const float* from = p.trajectories.data<float>() + l * row_;
      float* to = first_output_.data() + (p.first + l) * traj_;
      for (int64_t k = 0; k < traj_ / 2; ++k) to[2 * k] = from[k * width_], to[2 * k + 1] = from[k * width_ + 1];
    }
}

// Shards of one job hold disjoint sets; a copy of a shard would repeat them.
void DatasetReader::requireDisjoint() const {
  if (parts_.size() < 2) return;
  std::vector<int64_t> all;
  all.reserve(static_cast<size_t>(size_));
  for (const auto& p : parts_) all.insert(all.end(), p.index.data<int64_t>(), p.index.data<int64_t>() + p.index.rows());
  std::sort(all.begin(), all.end());
  if (const auto it = std::adjacent_find(all.begin(), all.end()); it != all.end())
    throw std::invalid_argument("set " + std::to_string(*it) + " is in more than one of the folders (a shard given "
                                "twice, or shards of different jobs?)");
}

const DatasetReader::Part& DatasetReader::part(int64_t i, int64_t& local) const {
  if (i < 0 || i >= size_) throw std::out_of_range("dataset row out of range");
  size_t k = parts_.size() - 1;
  while (parts_[k].first > i) --k;
  local = i - parts_[k].first;
  return parts_[k];
}

const double* DatasetReader::params(int64_t i) const {
  int64_t l = 0;
  const Part& p = part(i, l);
  return p.params.data<double>() + l * params_;
}

const float* DatasetReader::trajectory(int64_t i) const {
  if (!first_output_.empty()) {
    if (i < 0 || i >= size_) throw std::out_of_range("dataset row out of range");
    return first_output_.data() + i * traj_;
  }
  int64_t l = 0;
  const Part& p = part(i, l);
  return p.trajectories.data<float>() + l * traj_;
}

int64_t DatasetReader::index(int64_t i) const {
  int64_t l = 0;
  const Part& p = part(i, l);
  return p.index.data<int64_t>()[l];
}

bool DatasetReader::madeFrom(const std::string& model_text) const {
  if (model_hash_.rfind(kLegacyHash, 0) == 0) {
    char hex[17];
    std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(common::legacyFnv1a(model_text)));
    return model_hash_.substr(kLegacyHash.size()) == hex;
  }
  return model_hash_ == textHash(model_text);
}

}  // namespace mechsynth::synth
