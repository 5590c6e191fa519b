#include "mechsynth/synth/synthesis/path_index.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "mechsynth/common/atomic_file.hpp"
#include "mechsynth/common/bounded_read.hpp"
#include "mechsynth/common/byte_codec.hpp"
#include "mechsynth/synth/synthesis/model_identity.hpp"
#include "mechsynth/common/errors.hpp"

namespace mechsynth::synth {

namespace {

// Format 2 is sealed by the codec's XXH3-64; format 1 (the same layout,
// sealed by FNV-1a) is still read.
constexpr char kMagic[8] = {'M', 'S', 'P', 'I', 'D', 'X', 0, 2};
constexpr char kVersion1 = 1;
// 60,000 designs at 64 samples take 34 MB
constexpr size_t kIndexFileBudget = size_t{1} << 30;

// The sum over the points (x then y each) of the squared distance to the
// nearest place on the closed polygon through the cycle's n samples: to its
// segments, not its samples, so that a curve sampled more densely (a longer
// one) gains nothing.
float squaredDistanceToCycle(const float* c, size_t n, const std::vector<float>& points) {
  float sum = 0;
  for (size_t i = 0; i < points.size(); i += 2) {
    const float px = points[i], py = points[i + 1];
    float m = std::numeric_limits<float>::infinity();
    for (size_t j = 0; j < n; ++j) {
      const size_t k = j + 1 == n ? 0 : j + 1;
      const float ax = c[2 * j], ay = c[2 * j + 1], ex = c[2 * k] - ax, ey = c[2 * k + 1] - ay;
      const float dx = px - ax, dy = py - ay, ee = ex * ex + ey * ey;
      const float u = ee > 0 ? std::clamp((dx * ex + dy * ey) / ee, 0.0f, 1.0f) : 0.0f;
      const float rx = dx - u * ex, ry = dy - u * ey;
      m = std::min(m, rx * rx + ry * ry);
    }
    sum += m;
  }
  return sum;
}

}  // namespace

PathIndex buildPathIndex(const multibody::Model& model, const PathTrainingOptions& o) {
  PathTrainingOptions whole = o;
  whole.views = 0;
  const PathDesigns drawn = drawPathDesigns(model, whole, true);
  PathIndex idx;
  idx.model_identity = modelIdentity(model);
  idx.freedom = drawn.placement.freedom();
  idx.samples = o.samples;
  idx.sized = drawn.sized;
  for (int k : drawn.shape) idx.names.push_back(model.parameters()[static_cast<size_t>(k)].name);
  // one frame: the second is the first turned half a turn, and so is the query's
  for (size_t i = 0; i < drawn.designs.size(); ++i)
    for (const PathDescriptor& d : std::span(drawn.designs[i].whole).first(std::min<size_t>(1, drawn.designs[i].whole.size()))) {
      idx.descriptors.insert(idx.descriptors.end(), d.points.begin(), d.points.end());
      for (size_t j = 0; j < drawn.shape.size(); ++j)
        idx.shapes.push_back(drawn.designs[i].params[static_cast<size_t>(drawn.shape[j])] / (idx.sized[j] ? d.size : 1.0));
      idx.design.push_back(static_cast<int32_t>(i));
    }
  if (idx.entries() == 0) throw std::invalid_argument("no design's cycle spans a curve");
  return idx;
}

void savePathIndex(const std::string& path, const PathIndex& idx) {
  common::ByteWriter w(std::string(kMagic, 8));
  w.string(idx.model_identity);
  w.value<uint8_t>(idx.freedom.shift), w.value<uint8_t>(idx.freedom.rotate), w.value<uint8_t>(idx.freedom.scale);
  w.value<int32_t>(idx.samples);
  w.value<uint64_t>(idx.names.size());
  for (size_t j = 0; j < idx.names.size(); ++j) w.string(idx.names[j]), w.value<uint8_t>(idx.sized[j]);
  w.value<uint64_t>(idx.entries());
  w.values(idx.descriptors.data(), idx.descriptors.size());
  w.values(idx.shapes.data(), idx.shapes.size());
  w.values(idx.design.data(), idx.design.size());
  common::writeFileAtomically(path, std::move(w).sealed());
}

PathIndex loadPathIndex(const std::string& path) {
  const std::string b = common::readFileBounded(path, kIndexFileBudget, "path index");
  auto fail = [&](const std::string& why) { throw common::FileError(path + ": " + why); };
  if (b.size() < 8 || std::memcmp(b.data(), kMagic, 6) != 0) fail("not a mechsynth path index (mechsynth index-paths)");
  const bool version1 = std::memcmp(b.data(), kMagic, 7) == 0 && b[7] == kVersion1;
  if (std::memcmp(b.data(), kMagic, 8) != 0 && !version1) fail("unsupported path index version");
  if (b.size() < 16) fail("truncated");
  if (!common::sealIntact(b, version1)) fail("truncated or corrupt (checksum mismatch)");
  common::ByteReader r(b, 8, b.size() - 8, path);
  PathIndex idx;
  idx.model_identity = r.string();
  idx.freedom.shift = r.value<uint8_t>() != 0, idx.freedom.rotate = r.value<uint8_t>() != 0;
  idx.freedom.scale = r.value<uint8_t>() != 0;
  idx.samples = r.value<int32_t>();
  const auto names = r.value<uint64_t>();
  if (idx.samples < 3 || idx.samples > 4096 || names == 0 || names > 4096) fail("corrupt header");
  for (uint64_t j = 0; j < names; ++j) idx.names.push_back(r.string()), idx.sized.push_back(r.value<uint8_t>() != 0);
  const auto entries = r.value<uint64_t>();
  const size_t at = r.position(), per = 2 * static_cast<size_t>(idx.samples) * sizeof(float) + names * sizeof(double) + 4;
  if (entries == 0 || (b.size() - 8 - at) / per != entries || (b.size() - 8 - at) % per != 0) fail("corrupt entry count");
  const char* p = b.data() + at;
  auto take = [&p](auto& v, size_t n) {
    v.resize(n);
    std::memcpy(v.data(), p, n * sizeof(v[0]));
    p += n * sizeof(v[0]);
  };
  take(idx.descriptors, entries * 2 * static_cast<size_t>(idx.samples));
  take(idx.shapes, entries * names);
  take(idx.design, entries);
  return idx;
}

void requireIndexFor(const PathIndex& idx, const multibody::Model& model) {
  const std::string why = identityMismatch(idx.model_identity, modelIdentity(model));
  if (!why.empty()) throw std::invalid_argument("the path index was built for another model: " + why);
}

PathEstimates nearestPathDesigns(const PathIndex& idx, const multibody::Model& model, const std::vector<int>& index,
                                 std::span<const double> lower, std::span<const double> upper,
                                 std::span<const double> x, std::span<const double> y, int K) {
  std::vector<size_t> slot;  // per shape parameter, its design variable
  for (const auto& name : idx.names) {
    size_t k = 0;
    while (k < index.size() && model.parameters()[static_cast<size_t>(index[k])].name != name) ++k;
    if (k == index.size()) throw std::invalid_argument("the path index holds '" + name + "', which the design does not vary");
    slot.push_back(k);
  }
  const std::vector<PathDescriptor> query = describePath(x, y, idx.freedom, idx.samples);
  const size_t D = 2 * static_cast<size_t>(idx.samples), n = idx.names.size();
  // per design, its nearest frame's distance to the points in the nearest query frame
  const auto designs = static_cast<size_t>(idx.design.back()) + 1;
  std::vector<float> best(designs, std::numeric_limits<float>::infinity());
  std::vector<size_t> entryOf(designs, 0), frameOf(designs, 0);
  // the points themselves in each frame: a few points at random instants
  // cut the corners of their polygon, so its resampled descriptor is a poor
  // key (median one-shot RMSE 0.63 mm on 20 cases, against 0.28 so)
  std::vector<std::vector<float>> points;
  for (const PathDescriptor& q : query) points.push_back(q.inFrame(x, y));
  for (size_t e = 0; e < idx.entries(); ++e) {
    const float* v = idx.descriptors.data() + e * D;
    for (size_t f = 0; f < query.size(); ++f) {
      const float s = squaredDistanceToCycle(v, D / 2, points[f]);
      const auto d = static_cast<size_t>(idx.design[e]);
      if (s < best[d]) best[d] = s, entryOf[d] = e, frameOf[d] = f;
    }
  }
  std::vector<size_t> order(designs);
  std::iota(order.begin(), order.end(), 0);
  const size_t k = std::min(designs, static_cast<size_t>(std::max(K, 1)));
  std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(k), order.end(),
                    [&best](size_t a, size_t b) { return best[a] < best[b] || (best[a] == best[b] && a < b); });
  // the spread in units of the points' size; each design's in those of the frame it matched
  const double unit = query.front().size;
  PathEstimates est;
  est.spread.assign(index.size(), 0.0);
  std::vector<double> lo(n, std::numeric_limits<double>::infinity()), hi(n, -std::numeric_limits<double>::infinity());
  for (size_t e = 0; e < idx.entries(); ++e)
    for (size_t j = 0; j < n; ++j) lo[j] = std::min(lo[j], idx.shapes[e * n + j]), hi[j] = std::max(hi[j], idx.shapes[e * n + j]);
  for (size_t j = 0; j < n; ++j) est.spread[slot[j]] = (hi[j] - lo[j]) * (idx.sized[j] ? unit : 1.0);
  for (size_t r = 0; r < k; ++r) {
    if (!std::isfinite(best[order[r]])) break;
    const size_t e = entryOf[order[r]];
    const double size = query[frameOf[order[r]]].size;
    std::vector<double> v(index.size());
    for (size_t i = 0; i < v.size(); ++i) v[i] = 0.5 * (lower[i] + upper[i]);
    for (size_t j = 0; j < n; ++j)
      v[slot[j]] = std::clamp(idx.shapes[e * n + j] * (idx.sized[j] ? size : 1.0), lower[slot[j]], upper[slot[j]]);
    est.designs.push_back(std::move(v));
  }
  return est;
}

}  // namespace mechsynth::synth
