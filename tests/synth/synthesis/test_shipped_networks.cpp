// The networks shipped in examples/networks/ (the paper's three, trained on
// 239,350 sets): each still loads, names the six parameters with Table 1's
// ranges, and predicts the reference four-bar as well as it did when it was
// made. Scored against the closed form, independently of the engine.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "surrogate/model_file.hpp"
#include "surrogate/trainer.hpp"
#include "synth/reference/fourbar_closed_form.hpp"
#include "synth/reference/paper_case.hpp"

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
