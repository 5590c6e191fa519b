// Initialisation, Adam and the model file.
#include <doctest/doctest.h>

#include <cstdlib>
#include <filesystem>
#include <random>
#include <fstream>
#include "mechsynth/common/byte_codec.hpp"
#include <sstream>
#include <limits>
#include <unistd.h>

#include <cstdio>
#include <cstring>

#include <nlohmann/json.hpp>

#include "mechsynth/surrogate/adam.hpp"
#include "mechsynth/surrogate/init.hpp"
#include "mechsynth/surrogate/model_file.hpp"
#include "scratch_folder.hpp"

using namespace mechsynth::surrogate;

TEST_CASE("Keras initialisation: Glorot limits, orthogonal recurrent kernels, zero biases") {
  PaperNetworkOptions o;
  Sequential<float> net = paperNetwork<float>(o);
  initialisePaperNetwork(net, o, 42);
  const auto w = net.weights();
  const double limitW1 = std::sqrt(6.0 / (o.filters + 3 * o.gru1));
  CHECK(w[3]->cwiseAbs().maxCoeff() <= limitW1);
  CHECK(w[3]->cwiseAbs().maxCoeff() > 0.9 * limitW1);
  const Eigen::MatrixXf U = *w[4];  // 64 x 192, rows orthonormal
  CHECK((U * U.transpose() - Eigen::MatrixXf::Identity(64, 64)).cwiseAbs().maxCoeff() < 1e-5);
  CHECK(w[5]->isZero());
  Sequential<float> again = paperNetwork<float>(o);
  initialisePaperNetwork(again, o, 42);
  CHECK(*again.weights()[9] == *w[9]);  // seeded
}

TEST_CASE("Adam: the first step moves each weight by the learning rate, it minimises a quadratic") {
  Seq<double> w(1, 3), g(1, 3);
  w << 1.0, -2.0, 3.0;
  g << 0.5, -4.0, 1e-3;
  Adam<double> adam({0.01, 0.9, 0.999, 1e-12, 0.0});
  adam.step({&w}, {&g});
  CHECK(w(0, 0) == doctest::Approx(1.0 - 0.01).epsilon(1e-9));
  CHECK(w(0, 1) == doctest::Approx(-2.0 + 0.01).epsilon(1e-9));
  CHECK(w(0, 2) == doctest::Approx(3.0 - 0.01).epsilon(1e-6));
  CHECK(adam.steps() == 1);
  // f = |w - c|^2
  Seq<double> c(1, 3);
  c << 0.3, 0.7, -0.2;
  Adam<double> a2({0.05, 0.9, 0.999, 1e-8, 0.0});
  for (int k = 0; k < 3000; ++k) {
    const Seq<double> grad = 2 * (w - c);
    a2.step({&w}, {&grad});
  }
  CHECK((w - c).cwiseAbs().maxCoeff() < 1e-3);
}

TEST_CASE("SGD: w -= lr (momentum m + g), clipping scales the whole gradient to the norm") {
  Seq<double> w(1, 2), g(1, 2);
  w << 1.0, 2.0;
  g << 3.0, 4.0;  // norm 5
  AdamOptions o;
  o.sgd = true, o.learning_rate = 0.1, o.momentum = 0.5, o.clip_norm = 1.0;
  Adam<double> sgd(o);
  sgd.step({&w}, {&g});  // clipped to (0.6, 0.8)
  CHECK(w(0, 0) == doctest::Approx(1.0 - 0.06).epsilon(1e-14));
  CHECK(w(0, 1) == doctest::Approx(2.0 - 0.08).epsilon(1e-14));
  sgd.step({&w}, {&g});  // m = 0.5 (0.6, 0.8) + (0.6, 0.8)
  CHECK(w(0, 0) == doctest::Approx(0.94 - 0.09).epsilon(1e-14));
  CHECK(w(0, 1) == doctest::Approx(1.92 - 0.12).epsilon(1e-14));
}

TEST_CASE("model file: save and load give the same network, bad files are clear errors") {
  namespace fs = std::filesystem;
  const fs::path dir = mechsynth::testing::scratchFolder("mechsynth_net");
  SurrogateModel m;
  initialisePaperNetwork(m.net, m.arch, 7);
  m.names = {"xA", "yA", "xB", "yB", "xO2", "yO2"};
  m.lower = {0, 50, 200, 50, 200, 0};
  m.upper = {140, 190, 340, 190, 340, 90};
  m.input_offset = {150, 120};
  m.input_scale = {50, 50};
  const std::string path = (dir / "net.msnet").string();
  saveModel(path, m);
  const SurrogateModel back = loadModel(path);
  CHECK(back.names == m.names);
  CHECK(back.upper == m.upper);
  CHECK(back.input_scale == m.input_scale);
  Seq<float> x(500, 2);
  x.setRandom();
  Trace<float> a, b;
  m.net.forward(x, a);
  back.net.forward(x, b);
  CHECK(a.output == b.output);
  // truncated
  fs::copy_file(path, dir / "cut.msnet", fs::copy_options::overwrite_existing);
  fs::resize_file(dir / "cut.msnet", fs::file_size(path) / 2);
  CHECK_THROWS_WITH_AS(loadModel((dir / "cut.msnet").string()), doctest::Contains("truncated"), std::runtime_error);
  // foreign
  std::ofstream(dir / "foreign.msnet") << "hello, not a network";
  CHECK_THROWS_WITH_AS(loadModel((dir / "foreign.msnet").string()), doctest::Contains("not a mechsynth network file"),
                       std::runtime_error);
  CHECK_THROWS_WITH_AS(loadModel((dir / "missing.msnet").string()), doctest::Contains("cannot read"), std::invalid_argument);
  // Files that pass the checksum but are not this version's or hold nonsense:
  // each altered, then given a valid checksum again.
  const std::string good = [&] {
    std::ifstream in(path, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  }();
  auto resealed = [&](std::string bytes) {
    const uint64_t sum = mechsynth::common::xxh3(std::string_view(bytes).substr(0, bytes.size() - 8));
    std::memcpy(bytes.data() + bytes.size() - 8, &sum, 8);
    return bytes;
  };
  auto headerReplaced = [&](const std::string& from, const std::string& to) {
    std::string bytes = good;
    const auto at = bytes.find(from);
    REQUIRE(at != std::string::npos);
    bytes.replace(at, from.size(), to);
    return resealed(bytes);
  };
  std::string v3 = good;
  v3[7] = 3;  // version 3
  CHECK_THROWS_WITH(decodeModel(resealed(v3), "v3"), doctest::Contains("unsupported network file version"));
  // format 1 (sealed by FNV-1a), as the shipped networks are: still read, and the same network
  std::string v1 = good;
  v1[7] = 1;
  const uint64_t fnv = mechsynth::common::legacyFnv1a(std::string_view(v1).substr(0, v1.size() - 8));
  std::memcpy(v1.data() + v1.size() - 8, &fnv, 8);
  CHECK(decodeModel(v1, "v1").names == m.names);
  CHECK_THROWS_WITH(decodeModel(resealed(v1), "v1 sealed by XXH3"), doctest::Contains("checksum mismatch"));
  CHECK(decodeModel(resealed(good), "same").names == m.names);  // resealing alone changes nothing
  CHECK_THROWS_WITH(decodeModel(headerReplaced(" 64 16 ", " 32 16 "), "arch"), doctest::Contains("do not match"));
  std::string nanWeight = good;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(nanWeight.data() + nanWeight.size() - 8 - 4, &nan, 4);  // the last bias
  CHECK_THROWS_WITH(decodeModel(resealed(nanWeight), "nan"), doctest::Contains("not finite"));
  std::ostringstream range;
  range << "xA " << 0 << " " << 140;
  CHECK_THROWS_WITH(decodeModel(headerReplaced(range.str(), "xA 0 -14"), "range"), doctest::Contains("no finite range"));
  // a path network's reading (its frame, which outputs are sized) survives, before the model's identity
  SurrogateModel pm = decodeModel(good, "copy");
  pm.path = PathReading{true, true, false, 2.5, {true, false, true, true, false, false}};
  pm.model_identity = "model identity\n";
  const SurrogateModel pback = decodeModel(encodeModel(pm), "path");
  REQUIRE(pback.path.has_value());
  CHECK((pback.path->shift && pback.path->rotate && !pback.path->scale));
  CHECK(pback.path->sized == pm.path->sized);
  CHECK(pback.path->scale_per_size == 2.5);
  CHECK(pback.model_identity == pm.model_identity);
  CHECK(!decodeModel(good, "plain").path.has_value());
  const std::string pathBytes = encodeModel(pm);
  std::string cut = pathBytes;
  const auto at = cut.find("path 1 1 0 2.5 1 0 1 1 0 0\n");
  REQUIRE(at != std::string::npos);
  cut.replace(at, 27, "path 1 1 0 2.5 1 0 1\n");  // fewer flags than outputs
  CHECK_THROWS_WITH(decodeModel(resealed(cut), "cut path"), doctest::Contains("bad"));
  fs::remove_all(dir);
}

namespace {

namespace fs = std::filesystem;
const fs::path kGolden = fs::path(MECHSYNTH_SOURCE_DIR) / "tests" / "surrogate" / "golden";

// The network the PyTorch comparison runs: Keras initialisation (seed 11)
// with non-zero biases too, so that every mapped array matters.
SurrogateModel torchComparisonNetwork() {
  SurrogateModel m;
  initialisePaperNetwork(m.net, m.arch, 11);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<float> u(-0.2f, 0.2f);
  for (auto* w : m.net.weights())
    if (w->rows() <= 2)
      for (Eigen::Index k = 0; k < w->size(); ++k) w->data()[k] = u(rng);
  m.names = {"a", "b", "c", "d", "e", "f"};
  m.lower.assign(6, 0.0);
  m.upper.assign(6, 1.0);
  m.input_offset = {0, 0};
  m.input_scale = {1, 1};
  return m;
}

// Its input: x_k = sin(0.37 k) over the 500 x 2 values in row-major order.
Seq<float> torchComparisonInput() {
  Seq<float> x(500, 2);
  for (Eigen::Index k = 0; k < x.size(); ++k) x.data()[k] = std::sin(0.37f * static_cast<float>(k));
  return x;
}

}  // namespace

TEST_CASE("the paper network's forward pass matches the PyTorch peer's golden outputs within 1e-5") {
  // tests/surrogate/golden: the network file and the six outputs PyTorch
  // gave for it (made with the live test below, MECHSYNTH_WRITE_TORCH_GOLDEN=1),
  // so that the comparison runs where torch is not installed.
  const SurrogateModel m = loadModel((kGolden / "torch_comparison.msnet").string());
  std::ifstream in(kGolden / "torch_outputs.json");
  REQUIRE(in);
  const auto j = nlohmann::json::parse(in);
  const auto y = j["outputs"].get<std::vector<double>>();
  REQUIRE(y.size() == 6);
  Trace<float> tr;
  m.net.forward(torchComparisonInput(), tr);
  double worst = 0.0;
  for (int k = 0; k < 6; ++k) worst = std::max(worst, std::abs(static_cast<double>(tr.output(0, k)) - y[static_cast<size_t>(k)]));
  MESSAGE("max |mechsynth - PyTorch (" << j["peer"].get<std::string>() << ")| = " << worst);
  CHECK(worst < 1e-5);
  CHECK(tr.output.cwiseAbs().maxCoeff() > 0.05);  // outputs of a size that makes 1e-5 a test
  // and the golden network is the one the live comparison builds
  const SurrogateModel fresh = torchComparisonNetwork();
  Trace<float> tf;
  fresh.net.forward(torchComparisonInput(), tf);
  CHECK((tf.output - tr.output).cwiseAbs().maxCoeff() == 0.0f);
}

TEST_CASE("the paper network's forward pass matches the live PyTorch peer within 1e-5 (where python3-torch exists)") {
  const fs::path peers = fs::path(MECHSYNTH_SOURCE_DIR).parent_path() / "shared" / "peers";
  if (!fs::exists(peers / "torch_paper_net.py") || std::system("/usr/bin/python3 -c 'import torch' 2>/dev/null") != 0) {
    MESSAGE("python3-torch or the peer is not here: the golden outputs stand in");
    return;
  }
  const fs::path dir = mechsynth::testing::scratchFolder("mechsynth_torch");
  const SurrogateModel m = torchComparisonNetwork();
  saveModel((dir / "net.msnet").string(), m);
  const Seq<float> x = torchComparisonInput();
  {
    std::ofstream f(dir / "x.f32", std::ios::binary);
    f.write(reinterpret_cast<const char*>(x.data()), static_cast<std::streamsize>(x.size() * 4));
  }
  const std::string cmd = "/usr/bin/python3 " + std::string(MECHSYNTH_SOURCE_DIR) +
                          "/tests/surrogate/torch_equivalence.py " + peers.string() + " " + (dir / "net.msnet").string() +
                          " " + (dir / "x.f32").string() + " " + (dir / "y.f32").string();
  REQUIRE(std::system(cmd.c_str()) == 0);
  float y[6] = {};
  std::ifstream(dir / "y.f32", std::ios::binary).read(reinterpret_cast<char*>(y), sizeof y);
  Trace<float> tr;
  m.net.forward(x, tr);
  double worst = 0.0;
  for (int k = 0; k < 6; ++k) worst = std::max(worst, static_cast<double>(std::abs(tr.output(0, k) - y[k])));
  MESSAGE("max |mechsynth - PyTorch| = " << worst << " (outputs of order " << tr.output.cwiseAbs().maxCoeff() << ")");
  CHECK(worst < 1e-5);
  if (std::getenv("MECHSYNTH_WRITE_TORCH_GOLDEN")) {
    fs::create_directories(kGolden);
    fs::copy_file(dir / "net.msnet", kGolden / "torch_comparison.msnet", fs::copy_options::overwrite_existing);
    FILE* v = popen("/usr/bin/python3 -c 'import torch; print(torch.__version__)'", "r");
    char version[64] = {};
    if (v && std::fgets(version, sizeof version, v)) version[std::strcspn(version, "\n")] = 0;
    if (v) pclose(v);
    nlohmann::json out{{"peer", std::string("PyTorch ") + version + " (Debian python3-torch), shared/peers/torch_paper_net.py"},
                       {"input", "x_k = sin(0.37 k), 500 x 2 row-major, float32"},
                       {"outputs", std::vector<double>(y, y + 6)}};
    std::ofstream(kGolden / "torch_outputs.json") << out.dump(1) << "\n";
  }
  fs::remove_all(dir);
}
