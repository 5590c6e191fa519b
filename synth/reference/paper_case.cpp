#include "mechsynth/synth/reference/paper_case.hpp"

#include <cmath>

#include "mechsynth/multibody/builder/model_builder.hpp"
#include "mechsynth/synth/reference/fourbar_closed_form.hpp"

namespace mechsynth::synth {

using namespace mechsynth::multibody;

Model paperFourBar() {
  ModelBuilder b;
  const char* names[6] = {"xA", "yA", "xB", "yB", "xO2", "yO2"};
  const double nominal[6] = {70, 120, 270, 120, 270, 40};
  Expr p[6];
  for (int k = 0; k < 6; ++k) p[k] = b.addParameter(names[k], nominal[k], kPaperLower[k], kPaperUpper[k], 10.0);
  const auto O1 = b.addPoint("O1", {0.0, 0.0});
  const auto O2 = b.addPoint("O2", {p[4], p[5]});
  const auto A = b.addPoint("A", {p[0], p[1]});
  const auto B = b.addPoint("B", {p[2], p[3]});
  const auto E = b.addPoint("E", (b.point(A) + b.point(B)) / 2.0);
  const auto crank = b.addBody("crank", {O1, A});
  const auto coupler = b.addBody("coupler", {A, B, E});
  const auto rocker = b.addBody("rocker", {O2, B});
  b.addRevolute("O1", O1, kGround, crank);
  b.addRevolute("A", A, crank, coupler);
  b.addRevolute("B", B, coupler, rocker);
  b.addRevolute("O2", O2, rocker, kGround);
  b.addBodyAngleDriver("crank", crank, MotionLaw::constantSpeed(M_PI / 6.0));
  b.addOutput(E);
  b.setSpan({0.0, 1.0, kPaperSamples});
  return b.build();
}

std::vector<std::array<double, 6>> sampleValidPaperSets(std::mt19937_64& rng, int n) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<std::array<double, 6>> out;
  const FourBarClosedForm cf;
  while (static_cast<int>(out.size()) < n) {
    std::array<double, 6> p{};
    for (int k = 0; k < 6; ++k) p[k] = kPaperLower[k] + (kPaperUpper[k] - kPaperLower[k]) * u(rng);
    if (!cf.singular(p)) out.push_back(p);
  }
  return out;
}

}  // namespace mechsynth::synth
