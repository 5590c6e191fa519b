// Training sets: stored trajectories against the closed form, the valid /
// singular split against the closed-form classification, thread-count and
// shard invariance, resumption after kills, and clear errors.
#include <doctest/doctest.h>

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <functional>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <thread>

#include <nlohmann/json.hpp>

#include "mechsynth/common/byte_codec.hpp"
#include "mechsynth/multibody/format/linkage_format.hpp"
#include "mechsynth/multibody/builder/model_builder.hpp"
#include "mechsynth/synth/dataset/dataset.hpp"
#include "mechsynth/synth/dataset/parameter_space.hpp"
#include "mechsynth/synth/reference/fourbar_closed_form.hpp"
#include "mechsynth/synth/reference/paper_case.hpp"
#include "scratch_folder.hpp"

namespace fs = std::filesystem;
using namespace mechsynth;

extern char** environ;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path d = mechsynth::testing::scratchFolder("mechsynth_ds") / name;
  fs::remove_all(d);
  return d;
}

std::string fileBytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

const std::string kModelPath = std::string(MECHSYNTH_SOURCE_DIR) + "/examples/fourbar_paper.linkage";

synth::DatasetSummary make(const fs::path& out, int64_t n, int threads, int shard = 0, int shards = 1) {
  const multibody::Model m = multibody::loadLinkage(kModelPath);
  synth::DatasetOptions o;
  o.mode = synth::DatasetOptions::Mode::Random;
  o.random_count = n;
  o.seed = 7;
  o.out = out.string();
  o.threads = threads;
  o.shard = shard;
  o.shards = shards;
  o.chunk = 500;
  o.progress = false;
  return synth::generateDataset(m, fileBytes(kModelPath), kModelPath, o);
}

// Smallest |sin(transmission angle)| over a fine sampling of the 30 degrees.
double minSinMu(const std::array<double, 6>& p) {
  const double ux = p[2] - p[0], uy = p[3] - p[1], wx = p[2] - p[4], wy = p[3] - p[5];
  const double L2 = std::hypot(ux, uy), L3 = std::hypot(wx, wy);
  double best = 1.0;
  for (int k = 0; k <= 20000; ++k) {
    const double th = M_PI / 6 * k / 20000.0, c = std::cos(th), s = std::sin(th);
    const double ax = p[0] * c - p[1] * s - p[4], ay = p[0] * s + p[1] * c - p[5];
    const double Q = ax * ax + ay * ay;
    const double cmu = (L2 * L2 + L3 * L3 - Q) / (2 * L2 * L3);
    best = std::min(best, std::sqrt(std::max(0.0, 1 - cmu * cmu)) * (std::abs(cmu) <= 1 ? 1 : 0));
  }
  return best;
}

}  // namespace

TEST_CASE("2,000 random sets: stored trajectories and the valid/singular split agree with the closed form") {
  const fs::path out = scratch("random2000");
  const auto s = make(out, 2000, 2);
  CHECK(s.requested == 2000);
  CHECK(s.valid + s.singular == 2000);
  const synth::DatasetReader ds({out.string()});
  REQUIRE(ds.size() == s.valid);
  REQUIRE(ds.trajectoryFloats() == 1000);
  const synth::FourBarClosedForm cf;
  double worst = 0.0;
  std::set<int64_t> stored;
  for (int64_t i = 0; i < ds.size(); ++i) {
    std::array<double, 6> p{};
    std::copy(ds.params(i), ds.params(i) + 6, p.begin());
    Eigen::MatrixXd E;
    cf.trajectory(p, E);
    const float* t = ds.trajectory(i);
    for (int k = 0; k < 500; ++k)
      worst = std::max({worst, std::abs(t[2 * k] - E(k, 0)), std::abs(t[2 * k + 1] - E(k, 1))});
    stored.insert(ds.index(i));
  }
  MESSAGE("max |stored - closed form| = " << worst << " mm (float32)");
  CHECK(worst < 1e-4);
  // the split: regenerate each set from its number and classify it in closed form
  const multibody::Model m = multibody::loadLinkage(kModelPath);
  const auto space = synth::ParameterSpace::random(m, 2000, 7);
  int disagree = 0, disagreeFar = 0;
  for (int64_t i = 0; i < 2000; ++i) {
    std::array<double, 6> p{};
    space.at(i, p.data());
    const bool engineValid = stored.count(i) > 0;
    if (engineValid == !cf.singular(p)) continue;
    ++disagree;
    const double margin = minSinMu(p);
    MESSAGE("set " << i << ": engine " << (engineValid ? "valid" : "singular") << ", closed form "
                   << (engineValid ? "singular" : "valid") << ", min |sin mu| = " << margin);
    if (margin > 1e-3) ++disagreeFar;
  }
  MESSAGE(disagree << " of 2000 sets classified differently, all within a hair of a dead centre");
  CHECK(disagree <= 4);
  CHECK(disagreeFar == 0);
}

TEST_CASE("10,000 random sets: one thread and two threads give identical files, shards add up") {
  const fs::path one = scratch("t1"), two = scratch("t2");
  make(one, 10000, 1);  // 20 chunks of 500: each thread takes several
  make(two, 10000, 2);
  for (const char* f : {"params.npy", "trajectories.npy", "index.npy"})
    CHECK_MESSAGE(fileBytes(one / f) == fileBytes(two / f), f);
  CHECK(!fs::exists(one / "chunks"));
  // shard 0/2 and 1/2 together hold exactly the sets of the whole
  const fs::path s0 = scratch("s0"), s1 = scratch("s1");
  make(s0, 10000, 2, 0, 2);
  make(s1, 10000, 2, 1, 2);
  const synth::DatasetReader whole({one.string()}), halves({s0.string(), s1.string()});
  CHECK(halves.size() == whole.size());
  std::set<int64_t> a, b;
  for (int64_t i = 0; i < whole.size(); ++i) a.insert(whole.index(i));
  for (int64_t i = 0; i < halves.size(); ++i) b.insert(halves.index(i));
  CHECK(a == b);
  // a finished job is not redone
  const auto again = make(two, 10000, 2);
  CHECK(again.already_complete);
}

TEST_CASE("a run killed twice while it runs resumes from its chunks and gives byte-identical files") {
  // 40,000 sets in 400 chunks of 100: each kill lands once 10 more chunks
  // are on disk (polled every 2 ms), long before the end, at any speed.
  const int sets = 40000, chunk = 100, nchunks = sets / chunk;
  const fs::path ref = scratch("ref"), out = scratch("killed");
  make(ref, sets, 2);
  const std::string bin = MECHSYNTH_BINARY;
  std::vector<std::string> args = {bin,           "dataset",   kModelPath, "--random",         std::to_string(sets),
                                   "--seed",      "7",         "--out",    out.string(),       "--threads",
                                   "2",           "--chunk",   std::to_string(chunk), "--no-progress"};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  auto chunksOnDisk = [&] {
    std::error_code ec;
    int n = 0;
    for (const auto& e : fs::directory_iterator(out / "chunks", ec))
      if (e.path().extension() == ".bin" && e.path().filename().string().rfind("chunk_", 0) == 0) ++n;
    return n;
  };
  int killedRunning = 0;
  for (int attempt = 0; attempt < 3; ++attempt) {
    pid_t pid = 0;
    REQUIRE(posix_spawn(&pid, bin.c_str(), nullptr, nullptr, argv.data(), environ) == 0);
    int status = 0;
    if (attempt < 2) {
      const int target = chunksOnDisk() + 10 * (attempt + 1);
      while (chunksOnDisk() < target && ::waitpid(pid, &status, WNOHANG) == 0)
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
      if (::kill(pid, SIGKILL) == 0 && ::waitpid(pid, &status, 0) == pid && WIFSIGNALED(status)) ++killedRunning;
    } else {
      ::waitpid(pid, &status, 0);
      CHECK((WIFEXITED(status) && WEXITSTATUS(status) == 0));
    }
  }
  CHECK(killedRunning == 2);  // both kills hit a running job
  for (const char* f : {"params.npy", "trajectories.npy", "index.npy"})
    CHECK_MESSAGE(fileBytes(ref / f) == fileBytes(out / f), f);
  std::ifstream run(out / "run.json");
  const auto j = nlohmann::json::parse(run);
  const int reused = j["chunks_reused"].get<int>();
  MESSAGE("chunks reused by the final run: " << reused << " of " << nchunks);
  CHECK(reused >= 20);      // the chunks of the killed runs were taken, not redone
  CHECK(reused < nchunks);  // and the final run still had work to do
}

TEST_CASE("dataset errors are clear: an unwritable folder, a folder holding another job") {
  CHECK_THROWS_WITH_AS(make("/proc/mechsynth_cannot_write", 10, 1), doctest::Contains("cannot create"),
                       std::runtime_error);
  const fs::path out = scratch("other");
  make(out, 100, 1);
  CHECK_THROWS_WITH_AS(make(out, 200, 1), doctest::Contains("holds another dataset job"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(synth::DatasetReader({scratch("empty").string()}), doctest::Contains("no meta.json"),
                       std::invalid_argument);
}

TEST_CASE("a dataset knows the linkage text it was made from, an earlier mechsynth's folders too") {
  const fs::path out = scratch("made_from");
  make(out, 100, 1);
  const std::string text = fileBytes(kModelPath);
  CHECK(synth::DatasetReader({out.string()}).madeFrom(text));
  CHECK(!synth::DatasetReader({out.string()}).madeFrom(text + "\n"));
  // an earlier mechsynth named the model by FNV-1a under "fnv1a64"
  nlohmann::json meta = nlohmann::json::parse(fileBytes(out / "meta.json"));
  REQUIRE(meta["model"].contains("xxh3"));
  CHECK(meta["model"]["xxh3"] == common::xxh3Hex(text));
  char fnv[17];
  std::snprintf(fnv, sizeof fnv, "%016llx", static_cast<unsigned long long>(common::legacyFnv1a(text)));
  meta["model"].erase("xxh3");
  meta["model"]["fnv1a64"] = fnv;
  std::ofstream(out / "meta.json") << meta.dump(1) << "\n";
  const synth::DatasetReader earlier({out.string()}, synth::DatasetCheck::Header);
  CHECK(earlier.madeFrom(text));
  CHECK(!earlier.madeFrom(text + "\n"));
  // and its unfinished job is refused as an earlier mechsynth's, not as another job
  nlohmann::json job = nlohmann::json::parse(fileBytes(out / "job.json"));
  job["model_hash"] = fnv;
  job.erase("model_xxh3");
  std::ofstream(out / "job.json") << job.dump(1) << "\n";
  CHECK_THROWS_WITH_AS(make(out, 100, 1), doctest::Contains("a dataset job of an earlier mechsynth"),
                       std::invalid_argument);
}

TEST_CASE("npy files carry a standard header that the reader maps back") {
  const std::string h = common::npyHeader(common::NpyType::Float32, {3, 500, 2});
  CHECK(h.size() % 64 == 0);
  CHECK(h.substr(0, 6) == "\x93NUMPY");
  CHECK(h.find("{'descr': '<f4', 'fortran_order': False, 'shape': (3, 500, 2), }") != std::string::npos);
  CHECK(common::npyHeader(common::NpyType::Int64, {7}).find("'shape': (7,)") != std::string::npos);
  const fs::path f = scratch("a.npy");
  {
    std::ofstream o(f, std::ios::binary);
    o << common::npyHeader(common::NpyType::Float64, {2, 3});
    const double v[6] = {1, 2, 3, 4, 5, 6};
    o.write(reinterpret_cast<const char*>(v), sizeof v);
  }
  const common::NpyArray a(f.string());
  CHECK(a.rows() == 2);
  CHECK(a.rowSize() == 3);
  CHECK(a.data<double>()[4] == 5.0);
  std::ofstream(f, std::ios::binary | std::ios::app);  // no-op
  fs::resize_file(f, fs::file_size(f) - 8);
  CHECK_THROWS_WITH_AS(common::NpyArray(f.string()), doctest::Contains("truncated"), std::runtime_error);
}

TEST_CASE("the grid order is a permutation, and a 1 % shard samples the grid without bias") {
  multibody::ModelBuilder b;
  const auto a = b.addParameter("a", 0, 0, 6, 1), c = b.addParameter("c", 0, 0, 4, 1), d = b.addParameter("d", 0, 0, 2, 1);
  const auto O = b.addPoint("O", {0.0, 0.0});
  const auto P = b.addPoint("P", {a + 10.0, c + d});
  const auto bar = b.addBody("bar", {O, P});
  b.addRevolute("O", O, multibody::kGround, bar);
  b.addBodyAngleDriver("motor", bar, multibody::MotionLaw::constantSpeed(1.0));
  const auto space = synth::ParameterSpace::grid(b.build());
  REQUIRE(space.size() == 7 * 5 * 3);
  std::set<int64_t> seen;
  for (int64_t i = 0; i < space.size(); ++i) seen.insert(space.shuffled(i));
  CHECK(seen.size() == 105);
  CHECK(*seen.rbegin() == 104);
  // On the Table-1 grid, positions 0, 100, 200, ... hit the closed-form singular
  // fraction of the whole grid (0.4735) within sampling error.
  const multibody::Model m = synth::paperFourBar();
  const auto grid = synth::ParameterSpace::grid(m);
  CHECK(grid.size() == 7593750);
  const synth::FourBarClosedForm cf;
  int singular = 0;
  const int n = 20000;
  for (int64_t j = 0; j < n; ++j) {
    std::array<double, 6> p{};
    grid.at(grid.shuffled(j * 100), p.data());
    singular += cf.singular(p);
  }
  const double f = static_cast<double>(singular) / n;
  MESSAGE("singular fraction of the 1 % shard's first " << n << " sets: " << f);
  CHECK(std::abs(f - 0.4735) < 0.015);  // 4 sigma of the binomial sampling error
}

TEST_CASE("corrupted dataset files are refused by name: dtype, order, shape, size, non-finite values") {
  const fs::path good = scratch("tocorrupt");
  make(good, 400, 2);
  auto variant = [&](const std::string& name, const std::function<void(std::string&)>& corrupt) {
    const fs::path d = scratch(name);
    fs::remove_all(d);
    fs::create_directories(d);
    for (const auto& e : fs::directory_iterator(good)) fs::copy(e.path(), d / e.path().filename());
    std::string bytes = fileBytes(d / "trajectories.npy");
    corrupt(bytes);
    std::ofstream(d / "trajectories.npy", std::ios::binary) << bytes;
    return d.string();
  };
  auto replace = [](std::string from, std::string to) {
    return [=](std::string& b) {
      const auto at = b.find(from);
      REQUIRE(at != std::string::npos);
      b.replace(at, from.size(), to);
    };
  };
  const synth::DatasetReader ok({good.string()});
  const std::string rows = std::to_string(ok.size());
  struct Bad {
    std::string folder, says;
  };
  const Bad bad[] = {
      {variant("dtype", replace("'<f4'", "'<f8'")), "truncated"},
      {variant("order", replace("False", "True ")), "not in C order"},
      {variant("shape", replace("(" + rows + ", 500, 2)", "(" + rows + ", 400, 2)")), "header's shape says"},
      {variant("shape2", replace("(" + rows + ", 500, 2)", "(" + rows + ", 250, 4)")), "instants"},
      {variant("dtype2", replace("'<f4'", "'<i2'")), "unsupported dtype"},
      {variant("short", [](std::string& b) { b.resize(b.size() / 2); }), "truncated"},
      {variant("nan", [](std::string& b) { b.replace(b.size() - 4, 4, std::string("\x00\x00\xc0\x7f", 4)); }),
       "not finite"},
      {variant("inf", [](std::string& b) { b.replace(b.size() - 8, 4, std::string("\x00\x00\x80\x7f", 4)); }),
       "not finite"},
  };
  for (const auto& b : bad) {
    INFO(b.folder);
    CHECK_THROWS_WITH(synth::DatasetReader({b.folder}), doctest::Contains(b.says.c_str()));
  }
}

TEST_CASE("dataset --out: a folder holding someone's own params.npy is refused, not overwritten (exit 2)") {
  const fs::path d = scratch("users");
  fs::create_directories(d);
  std::ofstream(d / "params.npy") << "my own data";
  CHECK_THROWS_WITH_AS(make(d, 100, 1), doctest::Contains("that no mechsynth dataset job wrote"), std::invalid_argument);
  CHECK(fileBytes(d / "params.npy") == "my own data");
  const std::string cmd = std::string(MECHSYNTH_BINARY) + " dataset " + kModelPath + " --random 100 --out " +
                          d.string() + " --no-progress >/dev/null 2>&1";
  const int status = std::system(cmd.c_str());
  CHECK((WIFEXITED(status) && WEXITSTATUS(status) == 2));
  CHECK(fileBytes(d / "params.npy") == "my own data");
}

TEST_CASE("a dataset of a model with two outputs stores both, the reader gives training the first one's x, y") {
  const std::string path = std::string(MECHSYNTH_SOURCE_DIR) + "/examples/slider_crank_offset.linkage";
  const multibody::Model m = multibody::loadLinkage(path);
  REQUIRE(m.outputs().size() == 2);
  const fs::path out = scratch("two_outputs");
  synth::DatasetOptions o;
  o.random_count = 40;
  o.seed = 3;
  o.out = out.string();
  o.progress = false;
  const auto sum = synth::generateDataset(m, fileBytes(path), path, o);
  REQUIRE(sum.valid == 40);
  const common::NpyArray stored((out / "trajectories.npy").string());
  CHECK(stored.shape() == std::vector<int64_t>{40, m.span().samples, 4});
  const synth::DatasetReader data({out.string()});
  CHECK(data.trajectoryFloats() == 2 * m.span().samples);
  multibody::Simulator sim(m);
  for (int64_t i = 0; i < data.size(); i += 13) {
    const auto r = sim.run(std::span<const double>(data.params(i), static_cast<size_t>(m.np())));
    REQUIRE(r.summary.ok());
    const float* t = data.trajectory(i);
    double worst = 0;
    for (Eigen::Index k = 0; k < r.points.rows(); ++k)
      worst = std::max({worst, std::abs(t[2 * k] - r.points(k, 0)), std::abs(t[2 * k + 1] - r.points(k, 1))});
    CHECK(worst < 1e-3);  // float storage of a ~200 mm trajectory, at the dataset's tolerance
  }
}
