// Initialisation, Adam and the model file.
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "surrogate/adam.hpp"
#include "surrogate/init.hpp"
#include "surrogate/model_file.hpp"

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

TEST_CASE("Adam: the first step moves each weight by the learning rate; it minimises a quadratic") {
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

TEST_CASE("model file: save and load give the same network; bad files are clear errors") {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("mechsynth_net_" + std::to_string(::getpid()));
  fs::create_directories(dir);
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
  CHECK_THROWS_WITH_AS(loadModel((dir / "missing.msnet").string()), doctest::Contains("cannot read"), std::runtime_error);
  fs::remove_all(dir);
}
