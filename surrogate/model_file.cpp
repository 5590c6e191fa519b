#include "mechsynth/surrogate/model_file.hpp"

#include "mechsynth/common/atomic_file.hpp"
#include "mechsynth/common/bounded_read.hpp"

#include "mechsynth/common/byte_codec.hpp"
#include "mechsynth/common/errors.hpp"

#include <unistd.h>

#include <cstdio>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace mechsynth::surrogate {

namespace {

// Format 2 is sealed by the codec's XXH3-64; format 1 (the same layout,
// sealed by FNV-1a) is still read.
constexpr char kMagic[8] = {'M', 'S', 'N', 'E', 'T', 0, 0, 2};
constexpr char kVersion1 = 1;

std::string header(const SurrogateModel& m) {
  std::ostringstream os;
  os.precision(17);
  const auto& a = m.arch;
  os << "arch paper " << a.steps << ' ' << a.channels << ' ' << a.filters << ' ' << a.kernel << ' ' << a.pool << ' '
     << a.gru1 << ' ' << a.gru2 << ' ' << a.outputs << '\n';
  os << "outputs " << m.names.size();
  for (size_t k = 0; k < m.names.size(); ++k) os << ' ' << m.names[k] << ' ' << m.lower[k] << ' ' << m.upper[k];
  os << "\ninput " << m.input_offset.size();
  for (size_t k = 0; k < m.input_offset.size(); ++k) os << ' ' << m.input_offset[k] << ' ' << m.input_scale[k];
  os << '\n';
  if (m.path) {
    os << "path " << m.path->shift << ' ' << m.path->rotate << ' ' << m.path->scale << ' ' << m.path->scale_per_size;
    for (bool b : m.path->sized) os << ' ' << b;
    os << '\n';
  }
  if (m.mixture > 0) os << "mixture " << m.mixture << '\n';
  if (m.cvae.latent > 0) os << "cvae " << m.cvae.latent << ' ' << m.cvae.hidden << ' ' << m.cvae.candidates << '\n';
  // Last, so that readers that predate it still read the rest.
  if (!m.model_identity.empty()) os << "model " << m.model_identity.size() << '\n' << m.model_identity;
  return os.str();
}

}  // namespace

std::string encodeModel(const SurrogateModel& m) {
  if (m.names.size() != m.lower.size() || m.names.size() != m.upper.size() ||
      m.input_offset.size() != m.input_scale.size() || (m.path && m.path->sized.size() != m.names.size()))
    throw std::invalid_argument("saveModel: inconsistent normalisation");
  common::ByteWriter b(std::string(kMagic, 8));
  const std::string h = header(m);
  b.value(static_cast<uint32_t>(h.size()));
  b.values(h.data(), h.size());
  for (const auto* w : const_cast<SurrogateModel&>(m).allWeights()) {
    b.value(static_cast<uint32_t>(w->rows())), b.value(static_cast<uint32_t>(w->cols()));
    b.values(w->data(), static_cast<size_t>(w->size()));
  }
  return std::move(b).sealed();
}

void saveModel(const std::string& path, const SurrogateModel& m) { common::writeFileAtomically(path, encodeModel(m)); }

SurrogateModel loadModel(const std::string& path) {
  return decodeModel(common::readFileBounded(path, common::kNetworkFileBudget, "network file"), path);
}

namespace {

[[noreturn]] void fault(const std::string& path, const std::string& why) { throw common::FileError(path + ": " + why); }

// The header's optional lines (after the input line): a path line, a
// mixture line, a CVAE line, then the model's identity.
void readOptionalLines(std::istringstream& hs, size_t header_bytes, SurrogateModel& m, Cvae& cvae,
                       const std::string& path) {
  std::string key;
  size_t n = 0;
  if (hs >> key && key == "path") {
    PathReading p;
    bool sized = false;
    if (!(hs >> p.shift >> p.rotate >> p.scale >> p.scale_per_size) || !(std::isfinite(p.scale_per_size) && p.scale_per_size > 0))
      fault(path, "bad path line");
    for (size_t k = 0; k < m.names.size(); ++k) {
      if (!(hs >> sized)) fault(path, "bad path line");
      p.sized.push_back(sized);
    }
    m.path = p;
    key.clear();
    hs >> key;
  }
  if (key == "mixture") {
    if (!(hs >> m.mixture) || m.mixture < 1 || m.mixture > 1000) fault(path, "bad mixture line");
    key.clear();
    hs >> key;
  }
  if (key == "cvae") {
    if (!(hs >> cvae.latent >> cvae.hidden >> cvae.candidates) || cvae.latent < 1 || cvae.latent > 64 ||
        cvae.hidden < 1 || cvae.hidden > 100000 || cvae.candidates < 1 || cvae.candidates > 10000 || m.mixture > 0)
      fault(path, "bad cvae line");
    key.clear();
    hs >> key;
  }
  if (!key.empty()) {
    if (key != "model" || !(hs >> n) || n > header_bytes || hs.get() != '\n') fault(path, "bad model line");
    m.model_identity.resize(n);
    if (!hs.read(m.model_identity.data(), static_cast<std::streamsize>(n))) fault(path, "truncated model identity");
  }
}

// The header: architecture, outputs and their ranges, input normalisation,
// the optional lines; every value checked before any weight is allocated.
SurrogateModel readHeader(const std::string& text, Cvae& cvae, const std::string& path) {
  std::istringstream hs(text);
  SurrogateModel m;
  std::string key, kind;
  auto& a = m.arch;
  if (!(hs >> key >> kind >> a.steps >> a.channels >> a.filters >> a.kernel >> a.pool >> a.gru1 >> a.gru2 >> a.outputs) ||
      key != "arch" || kind != "paper")
    fault(path, "bad architecture line");
  size_t n = 0;
  if (!(hs >> key >> n) || key != "outputs" || n > 1000) fault(path, "bad outputs line");
  m.names.resize(n), m.lower.resize(n), m.upper.resize(n);
  for (size_t k = 0; k < n; ++k)
    if (!(hs >> m.names[k] >> m.lower[k] >> m.upper[k])) fault(path, "bad outputs line");
  if (!(hs >> key >> n) || key != "input" || n > 1000) fault(path, "bad input line");
  m.input_offset.resize(n), m.input_scale.resize(n);
  for (size_t k = 0; k < n; ++k)
    if (!(hs >> m.input_offset[k] >> m.input_scale[k])) fault(path, "bad input line");
  readOptionalLines(hs, text.size(), m, cvae, path);
  for (size_t k = 0; k < m.names.size(); ++k)
    if (!(std::isfinite(m.lower[k]) && std::isfinite(m.upper[k]) && m.lower[k] < m.upper[k]))
      fault(path, "output '" + m.names[k] + "' has no finite range");
  for (size_t k = 0; k < m.input_scale.size(); ++k)
    if (!(std::isfinite(m.input_offset[k]) && std::isfinite(m.input_scale[k]) && m.input_scale[k] > 0))
      fault(path, "input normalisation " + std::to_string(k) + " is not finite and positive");
  for (int v : {a.steps, a.channels, a.filters, a.kernel, a.pool, a.gru1, a.gru2, a.outputs})
    if (v < 1 || v > 10'000'000) fault(path, "bad architecture line");
  return m;
}

}  // namespace

SurrogateModel decodeModel(const std::string& b, const std::string& path) {
  if (b.size() < 8 || std::memcmp(b.data(), kMagic, 5) != 0) fault(path, "not a mechsynth network file");
  const bool version1 = std::memcmp(b.data(), kMagic, 7) == 0 && b[7] == kVersion1;
  if (std::memcmp(b.data(), kMagic, 8) != 0 && !version1) fault(path, "unsupported network file version");
  if (b.size() < 8 + 4 + 8) fault(path, "truncated");
  if (!common::sealIntact(b, version1)) fault(path, "truncated or corrupt (checksum mismatch)");
  uint32_t hl = 0;
  std::memcpy(&hl, b.data() + 8, 4);
  if (12 + static_cast<size_t>(hl) + 8 > b.size()) fault(path, "truncated header");
  Cvae cvae;
  SurrogateModel m = readHeader(b.substr(12, hl), cvae, path);
  // The architecture's weights must fit in the file before any is allocated:
  // a forged header cannot make the reader allocate gigabytes.
  const auto& a = m.arch;
  const double weights = double(a.channels) * a.kernel + double(a.channels) * a.filters +
                         3.0 * a.gru1 * (double(a.filters) + a.gru1) + 3.0 * a.gru2 * (double(a.gru1) + a.gru2) +
                         double(a.gru2) * a.outputs;
  if (4.0 * weights > static_cast<double>(b.size())) fault(path, "truncated weights (the file is smaller than its architecture)");
  const auto expected = m.mixture > 0 ? static_cast<size_t>(m.mixtureHead().outputs()) : m.names.size();
  if (cvae.latent == 0 && static_cast<size_t>(a.outputs) != expected)
    fault(path, "the architecture's outputs are not the named parameters");
  m.net = paperNetwork<float>(a);
  if (cvae.latent > 0) {
    const double extra = (double(a.outputs) + double(m.names.size()) + cvae.latent + 2.0) * cvae.hidden * 2;
    if (4.0 * extra > static_cast<double>(b.size())) fault(path, "truncated weights (the file is smaller than its CVAE)");
    m.makeCvae(cvae);
  }
  size_t pos = 12 + hl;
  for (auto* w : m.allWeights()) {
    uint32_t r = 0, c = 0;
    if (pos + 8 > b.size() - 8) fault(path, "truncated weights");
    std::memcpy(&r, b.data() + pos, 4);
    std::memcpy(&c, b.data() + pos + 4, 4);
    pos += 8;
    if (r != w->rows() || c != w->cols()) fault(path, "weights do not match the architecture");
    const size_t bytes = static_cast<size_t>(r) * c * 4;
    if (pos + bytes > b.size() - 8) fault(path, "truncated weights");
    std::memcpy(w->data(), b.data() + pos, bytes);
    if (!w->allFinite()) fault(path, "a weight is not finite (saved from a diverged training?)");
    pos += bytes;
  }
  if (pos != b.size() - 8) fault(path, "trailing bytes after the weights");
  return m;
}

}  // namespace mechsynth::surrogate
