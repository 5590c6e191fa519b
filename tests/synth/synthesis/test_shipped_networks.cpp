// The networks shipped in examples/networks/ (the paper's three, trained on
// 239,350 sets): each still loads, names the six parameters with Table 1's
// ranges, and predicts the reference four-bar as well as it did when it was
// made. Scored against the closed form, independently of the engine.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "mechsynth/multibody/format/linkage_format.hpp"
#include "mechsynth/surrogate/model_file.hpp"
#include "mechsynth/surrogate/trainer.hpp"
#include "mechsynth/synth/reference/fourbar_closed_form.hpp"
#include "mechsynth/synth/comparison/comparison.hpp"
#include "mechsynth/synth/synthesis/path_network.hpp"
#include "mechsynth/synth/reference/paper_case.hpp"

using namespace mechsynth;

TEST_CASE("shipped networks: each loads and predicts 40 random four-bars at a median RMSE below 0.65 mm") {
  std::mt19937_64 rng(20231);
  const auto sets = synth::sampleValidPaperSets(rng, 40);
  const synth::FourBarClosedForm cf;
  for (const char* name : {"lambda0", "lambda0.3", "lambda0.9"}) {
    const std::string path = std::string(MECHSYNTH_SOURCE_DIR) + "/examples/networks/" + name + ".msnet";
    const surrogate::SurrogateModel m = surrogate::loadModel(path);
    CHECK(m.names == std::vector<std::string>{"xA", "yA", "xB", "yB", "xO2", "yO2"});
    CHECK(m.lower == std::vector<double>(synth::kPaperLower.begin(), synth::kPaperLower.end()));
    CHECK(m.upper == std::vector<double>(synth::kPaperUpper.begin(), synth::kPaperUpper.end()));
    CHECK(m.net.parameterCount() == 22960);
    std::vector<double> rmse;
    Eigen::MatrixXd E, Ehat;
    std::vector<float> traj(2 * synth::kPaperSamples);
    for (const auto& p : sets) {
      REQUIRE(cf.trajectory(p, E));
      for (int k = 0; k < synth::kPaperSamples; ++k)
        traj[2 * k] = static_cast<float>(E(k, 0)), traj[2 * k + 1] = static_cast<float>(E(k, 1));
      const std::vector<double> q = surrogate::predict(m, traj.data());
      REQUIRE(q.size() == 6);
      // a singular estimate scores as far off
      rmse.push_back(cf.trajectory({q[0], q[1], q[2], q[3], q[4], q[5]}, Ehat)
                         ? std::sqrt((E - Ehat).rowwise().squaredNorm().mean())
                         : 1e3);
    }
    std::sort(rmse.begin(), rmse.end());
    const double median = 0.5 * (rmse[19] + rmse[20]);
    MESSAGE(std::string(name) << ": median trajectory RMSE " << median << " mm over 40 sets, worst " << rmse.back() << " mm");
    CHECK(median < 0.65);  // 0.45, 0.39, 0.33 mm when shipped
  }
}

// The timing-free network of the nine-variable four-bar (fourbar9_paths.msnet,
// `mechsynth train-paths`, examples/networks/README.md): it loads as a path
// network of the six lengths' proportions; its placed estimates of untimed
// cases (10 points at unknown instants of a random design) trace the points
// where a network blind to them (zero weights: one fixed shape) cannot; and
// its hybrid solves cases from them without the global search.
TEST_CASE("shipped path network: its placed estimates beat a blind network's on 40 untimed cases, and hybrid solves from them" * doctest::test_suite("slow")) {
  const std::string dir = std::string(MECHSYNTH_SOURCE_DIR) + "/examples/";
  const surrogate::SurrogateModel net = surrogate::loadModel(dir + "networks/fourbar9_paths.msnet");
  REQUIRE(net.path.has_value());
  CHECK((net.path->shift && net.path->rotate && net.path->scale));
  CHECK(net.names == std::vector<std::string>{"r1", "r2", "r3", "r4", "rcx", "rcy"});
  const multibody::Model model = multibody::loadLinkage(dir + "classical/fourbar9.linkage");
  // a network of the same form whose outputs ignore the path: one shape for every path
  surrogate::SurrogateModel blind = surrogate::decodeModel(surrogate::encodeModel(net), "blind");
  for (auto* w : blind.net.weights()) w->setZero();
  synth::ComparisonOptions o;
  o.cases = 40, o.seed = 11, o.free_points = 10, o.progress = false;
  const auto cases = synth::runComparison(model, {{"network", synth::Method::Surrogate, &net},
                                                  {"blind", synth::Method::Surrogate, &blind}}, o);
  auto medianOver = [&](size_t method) {  // the placed estimate's RMSE over the path's size
    std::vector<double> v;
    for (const auto& c : cases) v.push_back(c.result[method].singular ? 1.0 : c.result[method].rmse / c.size);
    std::sort(v.begin(), v.end());
    return 0.5 * (v[19] + v[20]);
  };
  const double network = medianOver(0), blindMedian = medianOver(1);
  MESSAGE("placed estimate's RMSE / path size, median of 40 (a singular one counts 1): network " << network
                                                                                                  << ", blind " << blindMedian);
  CHECK(network < 0.3);
  CHECK(network < 0.5 * blindMedian);
  // the hybrid, its global fallback small (one round of 8 descents): the cost of a test
  o.cases = 4, o.seed = 2, o.solver.global_restarts = 0, o.solver.multistarts = 8;
  const auto solved = synth::runComparison(model, {{"hybrid", synth::Method::Hybrid, &net}}, o);
  int exact = 0, fromNetwork = 0;
  for (const auto& c : solved) {
    const synth::SynthesisResult& h = c.result[0];
    INFO(h.termination);
    exact += h.rmse <= 1e-6 * c.size && !h.singular;
    fromNetwork += h.rmse <= 1e-6 * c.size && h.termination.find("then global") == std::string::npos;
  }
  MESSAGE("hybrid: " << exact << " of 4 within 1e-6 of the size, " << fromNetwork << " without the global search");
  CHECK(exact >= 3);
  CHECK(fromNetwork >= 2);
}

// How much of each output 10 points determine: R^2 of the shipped path
// network's predictions on fresh views (another seed than its training set's).
// The crank and ground link are told well; the coupler and rocker hardly (many
// four-bars trace nearly the same curve): the README's numbers.
TEST_CASE("shipped path network: R^2 of its outputs on 1,200 fresh 10-point views") {
  const std::string dir = std::string(MECHSYNTH_SOURCE_DIR) + "/examples/";
  const surrogate::SurrogateModel net = surrogate::loadModel(dir + "networks/fourbar9_paths.msnet");
  const multibody::Model model = multibody::loadLinkage(dir + "classical/fourbar9.linkage");
  synth::PathTrainingOptions o;
  o.designs = 600, o.views = 1, o.points_min = o.points_max = 10, o.seed = 999, o.progress = false;
  const synth::PathTrainingSet fresh = synth::makePathTrainingSet(model, o);
  REQUIRE(fresh.network.names == net.names);
  const size_t P = net.names.size();
  const auto n = fresh.data.size();
  std::vector<double> mean(P, 0.0), var(P, 0.0), mse(P, 0.0);
  for (int64_t i = 0; i < n; ++i)
    for (size_t j = 0; j < P; ++j) mean[j] += fresh.data.params(i)[j] / static_cast<double>(n);
  for (int64_t i = 0; i < n; ++i) {
    const std::vector<double> p = surrogate::predict(net, fresh.data.trajectory(i));
    for (size_t j = 0; j < P; ++j) {
      const double u = fresh.data.params(i)[j];
      var[j] += (u - mean[j]) * (u - mean[j]), mse[j] += (u - p[j]) * (u - p[j]);
    }
  }
  std::vector<double> r2(P);
  for (size_t j = 0; j < P; ++j) r2[j] = 1.0 - mse[j] / var[j];
  MESSAGE("R^2 r1 " << r2[0] << ", r2 " << r2[1] << ", r3 " << r2[2] << ", r4 " << r2[3] << ", rcx " << r2[4]
                    << ", rcy " << r2[5]);
  CHECK(n == 1200);
  CHECK(r2[0] > 0.6);  // 0.70 on seed 999's 3,000 views
  CHECK(r2[1] > 0.6);  // 0.71
  CHECK(r2[4] > 0.1);  // 0.20
  CHECK(r2[5] > 0.1);  // 0.19
}

// The mixture network of the nine-variable four-bar
// (fourbar9_paths_mixture8.msnet, train-paths --mixture 8 on 20,000 designs):
// its best placed candidate of 16 passes 40 untimed cases' points nearer than
// the shipped regression network's, trained on three times as many designs
// (measured 0.58 mm against 1.58), and traces the whole cycle about as alike
// (Chamfer 0.156 against 0.150; on the same 20,000 designs the mixture wins
// both: docs/benchmarks.md).
TEST_CASE("shipped mixture path network: its best of 16 candidates against the regression on 40 untimed cases" * doctest::test_suite("slow")) {
  const std::string dir = std::string(MECHSYNTH_SOURCE_DIR) + "/examples/";
  const surrogate::SurrogateModel mixture = surrogate::loadModel(dir + "networks/fourbar9_paths_mixture8.msnet");
  const surrogate::SurrogateModel regression = surrogate::loadModel(dir + "networks/fourbar9_paths.msnet");
  CHECK(mixture.mixture == 8);
  const multibody::Model model = multibody::loadLinkage(dir + "classical/fourbar9.linkage");
  synth::ComparisonOptions o;
  o.cases = 40, o.seed = 11, o.free_points = 10, o.progress = false;
  const auto cases = synth::runComparison(model, {{"mixture", synth::Method::Surrogate, &mixture},
                                                  {"regression", synth::Method::Surrogate, &regression}}, o);
  const synth::MethodStats m = synth::summarise(cases, 0, "mixture"), r = synth::summarise(cases, 1, "regression");
  MESSAGE("one-shot RMSE median: mixture " << m.rmse_median << " mm, regression " << r.rmse_median << " mm; Chamfer median "
                                           << m.chamfer_median << " against " << r.chamfer_median);
  for (const auto& c : cases) CHECK(c.result[0].candidates == 16);
  CHECK(m.rmse_median < 0.8 * r.rmse_median);
  CHECK(m.chamfer_median < 1.1 * r.chamfer_median);
  CHECK(m.candidates_complete > 0.8);
}

// The conditional VAE of the nine-variable four-bar
// (fourbar9_paths_cvae4.msnet, train-paths --cvae 4 on the mixture's 20,000
// designs in half its training time): its best placed candidate of 16
// traces the whole cycle closer than the mixture's and passes the points
// nearer than the regression's (measured on these 40: Chamfer median 0.110
// against 0.156, RMSE 0.49 mm against 1.58).
TEST_CASE("shipped CVAE path network: its best of 16 candidates against the mixture and the regression on 40 untimed cases" * doctest::test_suite("slow")) {
  const std::string dir = std::string(MECHSYNTH_SOURCE_DIR) + "/examples/";
  const surrogate::SurrogateModel cvae = surrogate::loadModel(dir + "networks/fourbar9_paths_cvae4.msnet");
  const surrogate::SurrogateModel mixture = surrogate::loadModel(dir + "networks/fourbar9_paths_mixture8.msnet");
  const surrogate::SurrogateModel regression = surrogate::loadModel(dir + "networks/fourbar9_paths.msnet");
  CHECK(cvae.cvae.latent == 4);
  const multibody::Model model = multibody::loadLinkage(dir + "classical/fourbar9.linkage");
  synth::ComparisonOptions o;
  o.cases = 40, o.seed = 11, o.free_points = 10, o.progress = false;
  const auto cases = synth::runComparison(model, {{"cvae", synth::Method::Surrogate, &cvae},
                                                  {"mixture", synth::Method::Surrogate, &mixture},
                                                  {"regression", synth::Method::Surrogate, &regression}}, o);
  const synth::MethodStats c = synth::summarise(cases, 0, "cvae"), m = synth::summarise(cases, 1, "mixture"),
                           r = synth::summarise(cases, 2, "regression");
  MESSAGE("one-shot RMSE median: cvae " << c.rmse_median << " mm, mixture " << m.rmse_median << " mm, regression "
                                        << r.rmse_median << " mm; Chamfer median " << c.chamfer_median << ", "
                                        << m.chamfer_median << ", " << r.chamfer_median);
  for (const auto& k : cases) CHECK(k.result[0].candidates == 16);
  CHECK(c.rmse_median < 0.8 * r.rmse_median);
  CHECK(c.chamfer_median < m.chamfer_median);
  CHECK(c.candidates_complete > 0.8);
}

// The general four-bar's generative networks (train --mixture 8 / --cvae 4
// on 98,507 sets, 12 epochs): on 20 random timed cases their best-fitting
// candidate of 8 lies within a few millimetres (on 100 cases: median 2.57
// and 2.70 mm), well inside the 7.5 mm of a regression on the same data.
TEST_CASE("shipped general four-bar networks: the mixture and the CVAE, 8 candidates, one shot on 20 timed cases") {
  const std::string dir = std::string(MECHSYNTH_SOURCE_DIR) + "/examples/";
  const surrogate::SurrogateModel mixture = surrogate::loadModel(dir + "networks/fourbar_general_mixture8.msnet");
  const surrogate::SurrogateModel cvae = surrogate::loadModel(dir + "networks/fourbar_general_cvae4.msnet");
  CHECK(mixture.mixture == 8);
  CHECK(cvae.cvae.latent == 4);
  const multibody::Model model = multibody::loadLinkage(dir + "fourbar_general.linkage");
  synth::ComparisonOptions o;
  o.cases = 20, o.seed = 5, o.progress = false;
  const auto cases = synth::runComparison(model, {{"mixture", synth::Method::Surrogate, &mixture},
                                                  {"cvae", synth::Method::Surrogate, &cvae}}, o);
  const synth::MethodStats m = synth::summarise(cases, 0, "mixture"), c = synth::summarise(cases, 1, "cvae");
  MESSAGE("one-shot RMSE median: mixture " << m.rmse_median << " mm, cvae " << c.rmse_median << " mm");
  for (const auto& k : cases) {
    CHECK(k.result[0].candidates == 8);
    CHECK(k.result[1].candidates == 8);
  }
  CHECK(m.rmse_median < 4.0);
  CHECK(c.rmse_median < 4.0);
}
