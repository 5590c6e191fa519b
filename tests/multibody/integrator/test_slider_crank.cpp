// The offset slider-crank against its closed form: crank r at angle
// theta = theta0 + 360 t deg, rod l, slider on the line y = e, so that
//   B = (r cos theta + S, e),  S = sqrt(l^2 - (e - r sin theta)^2),
// and B's derivatives with respect to r, l, e and theta0 by differentiating
// that formula. Positions within 1e-6 mm, sensitivities within 1e-6 of the
// largest, over seeded random parameter sets (in-line ones among them).
#include <doctest/doctest.h>

#include <cmath>
#include <random>

#include "multibody/format/linkage_format.hpp"
#include "multibody/integrator/simulator.hpp"

using namespace mechsynth::multibody;

namespace {

const char* kSliderCrank = R"(units length mm angle deg time s
param r = 40 in [20, 60]
param l = 120 in [90, 160]
param e = 15 in [-30, 30]
param th0 = 30 in [0, 90]
point O = (0, 0)
point A = polar(r, th0)
point B = (A.x + sqrt(l * l - (e - A.y) * (e - A.y)), e)
point C = B + (20, 0)
body crank O A
body rod A B
body slider B C
revolute O ground crank
revolute A crank rod
revolute B rod slider
prismatic B ground slider angle 0
drive crank angle = 360 * t
simulate t = 0 .. 1 samples 201
output B
)";

}  // namespace

TEST_CASE("slider-crank: the slider against the closed form, positions and sensitivities, random sets") {
  const Model m = parseLinkage(kSliderCrank, "slider_crank.linkage");
  REQUIRE(m.dof() == 0);
  REQUIRE(m.prismatics().size() == 1);
  SimulatorOptions o;
  o.sensitivities = true;
  o.rtol = 1e-10;
  Simulator sim(m, o);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> ur(20, 60), ul(90, 160), ue(-30, 30), ut(0, 90);
  for (int set = 0; set < 12; ++set) {
    const double r = ur(rng), l = ul(rng), e = set % 4 == 0 ? 0.0 : ue(rng), th0 = ut(rng);
    if (l < r + std::abs(e) + 5) continue;  // keep a full-turning crank
    CAPTURE(set);
    const auto res = sim.run(std::vector<double>{r, l, e, th0});
    REQUIRE(res.summary.ok());
    double worst_pos = 0, worst_sens = 0, largest = 0;
    for (Eigen::Index k = 0; k < res.t.size(); ++k) {
      const double th = (th0 + 360.0 * res.t(k)) * M_PI / 180.0, c = std::cos(th), s = std::sin(th);
      const double h = e - r * s, S = std::sqrt(l * l - h * h);
      worst_pos = std::max({worst_pos, std::abs(res.points(k, 0) - (r * c + S)), std::abs(res.points(k, 1) - e)});
      // d B.x / d (r, l, e, th0 [deg])
      const double dx[4] = {c + h * s / S, l / S, -h / S, (-r * s + h * r * c / S) * M_PI / 180.0};
      const double dy[4] = {0, 0, 1, 0};
      for (int j = 0; j < 4; ++j) {
        largest = std::max(largest, std::abs(dx[j]));
        worst_sens = std::max({worst_sens, std::abs(res.dpoints[static_cast<size_t>(j)](k, 0) - dx[j]),
                               std::abs(res.dpoints[static_cast<size_t>(j)](k, 1) - dy[j])});
      }
    }
    CHECK(worst_pos < 1e-6);
    CHECK(worst_sens < 1e-6 * largest);
  }
}
