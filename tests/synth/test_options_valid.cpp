// Every options struct says whether it makes sense, and why not: the
// defaults do, and one bad field of each is named.
#include <doctest/doctest.h>

#include <string>

#include "mechsynth/multibody/analysis/derivative_check.hpp"
#include "mechsynth/multibody/integrator/simulator.hpp"
#include "mechsynth/surrogate/trainer.hpp"
#include "mechsynth/synth/comparison/comparison.hpp"
#include "mechsynth/synth/dataset/dataset.hpp"
#include "mechsynth/synth/synthesis/path_network.hpp"
#include "mechsynth/synth/synthesis/solver_options.hpp"

using namespace mechsynth;

namespace {

// The defaults pass; `spoil` makes a copy fail, its reason containing `says`.
template <class O, class Spoil>
void checkOptions(const O& defaults, Spoil spoil, const std::string& says) {
  std::string why;
  CHECK(defaults.isValid(&why));
  CHECK(defaults.isValid(nullptr));
  O bad = defaults;
  spoil(bad);
  CHECK_FALSE(bad.isValid(&why));
  CHECK_MESSAGE(why.find(says) != std::string::npos, why);
  CHECK_FALSE(bad.isValid(nullptr));
}

}  // namespace

TEST_CASE("options structs: the defaults are valid, and a bad field says what is wrong") {
  checkOptions(multibody::SimulatorOptions{}, [](auto& o) { o.rtol = -1; }, "tolerances");
  checkOptions(multibody::DerivativeCheckOptions{}, [](auto& o) { o.relative_step = 0.7; }, "relative step");
  checkOptions(surrogate::AdamOptions{}, [](auto& o) { o.beta2 = 1.0; }, "betas");
  checkOptions(surrogate::TrainOptions{}, [](auto& o) { o.lambda = 1.5; }, "lambda");
  checkOptions(surrogate::TrainOptions{}, [](auto& o) { o.adam.learning_rate = 0; }, "learning rate");
  checkOptions(synth::SolverOptions{}, [](auto& o) { o.max_evals = 0; }, "max_evals");
  checkOptions(synth::DatasetOptions{}, [](auto& o) { o.shard = 3; }, "shard");
  checkOptions(synth::DatasetOptions{}, [](auto& o) { o.simulator.rtol = -1; }, "simulator options");
  checkOptions(synth::ComparisonOptions{}, [](auto& o) { o.free_points = 2; }, "3 points");
  checkOptions(synth::ComparisonOptions{}, [](auto& o) { o.solver.solutions = 0; }, "solutions");
  checkOptions(synth::PathTrainingOptions{}, [](auto& o) { o.mixture = 4, o.cvae = 2; }, "not both");
}
