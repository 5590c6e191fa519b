// The offset slider-crank against its closed form: crank r at angle
// theta = theta0 + 360 t deg, rod l, slider on the line y = e, so that
//   B = (r cos theta + S, e),  S = sqrt(l^2 - (e - r sin theta)^2),
// and B's derivatives with respect to r, l, e and theta0 by differentiating
// that formula. Positions within 1e-6 mm, sensitivities within 1e-6 of the
// largest, over seeded random parameter sets (in-line ones among them).
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>

#include "mechsynth/multibody/format/linkage_format.hpp"
#include "mechsynth/multibody/integrator/simulator.hpp"
#include "closed_form_check.hpp"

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

namespace {

using mechsynth::testing::checkAgainstClosedForm;
using mechsynth::testing::ClosedForm;

Model example(const char* name) { return loadLinkage(std::string(MECHSYNTH_SOURCE_DIR "/examples/") + name); }

}  // namespace

TEST_CASE("in-line slider-crank example: closed form over random sets, and the stroke is 2 r") {
  const Model m = example("slider_crank_inline.linkage");
  const ClosedForm f = [](const std::vector<double>& p, const Eigen::VectorXd& t) {
    const double r = p[0], l = p[1], th0 = p[2];
    Eigen::MatrixXd B(t.size(), 2);
    for (Eigen::Index k = 0; k < t.size(); ++k) {
      const double th = (th0 + 360.0 * t(k)) * M_PI / 180.0;
      B(k, 0) = r * std::cos(th) + std::sqrt(l * l - r * r * std::sin(th) * std::sin(th));
      B(k, 1) = 0.0;
    }
    return B;
  };
  MESSAGE("in-line slider-crank: worst position error " << checkAgainstClosedForm(m, f, 10, 21) << " mm");
  Simulator sim(m);
  const auto res = sim.run(m.nominal());  // th0 = 0: both dead centres are samples
  REQUIRE(res.summary.ok());
  const double stroke = res.points.col(0).maxCoeff() - res.points.col(0).minCoeff();
  CHECK(std::abs(stroke - 2 * m.nominal()[0]) < 1e-6);
}

TEST_CASE("Whitworth quick-return example: the ram against the closed form over random sets") {
  const Model m = example("whitworth_quick_return.linkage");
  REQUIRE(m.prismatics().size() == 2);  // the block on the turning lever, the ram on ground
  const ClosedForm f = [](const std::vector<double>& p, const Eigen::VectorXd& t) {
    const double d = p[0], r = p[1], R = p[2], l = p[3], yr = p[4], th0 = p[5];
    Eigen::MatrixXd D(t.size(), 2);
    for (Eigen::Index k = 0; k < t.size(); ++k) {
      const double th = (th0 + 360.0 * t(k)) * M_PI / 180.0;
      const double psi = std::atan2(r * std::sin(th) + d, r * std::cos(th));
      const double cx = -R * std::cos(psi), cy = -d - R * std::sin(psi);
      D(k, 0) = cx + std::sqrt(l * l - (yr - cy) * (yr - cy));
      D(k, 1) = yr;
    }
    return D;
  };
  MESSAGE("Whitworth: worst position error " << checkAgainstClosedForm(m, f, 10, 22) << " mm");
}

TEST_CASE("knuckle-joint press example: the ram against the closed form over random sets") {
  const Model m = example("knuckle_press.linkage");
  const ClosedForm f = [](const std::vector<double>& p, const Eigen::VectorXd& t) {
    const double r = p[0], c = p[1], a = p[2], b = p[3], th0 = p[4];
    Eigen::MatrixXd R(t.size(), 2);
    for (Eigen::Index k = 0; k < t.size(); ++k) {
      const double th = (th0 + 360.0 * t(k)) * M_PI / 180.0;
      const Eigen::Vector2d A(160 + r * std::cos(th), -80 + r * std::sin(th));
      // K: distance c from A and a from F = (0, 0), left of A -> F
      const Eigen::Vector2d d = -A;
      const double L = d.norm(), x = (c * c - a * a + L * L) / (2 * L), h = std::sqrt(c * c - x * x);
      const Eigen::Vector2d u = d / L, left(-u.y(), u.x());
      const Eigen::Vector2d K = A + x * u + h * left;
      R(k, 0) = 0.0;
      R(k, 1) = K.y() - std::sqrt(b * b - K.x() * K.x());
    }
    return R;
  };
  MESSAGE("knuckle press: worst position error " << checkAgainstClosedForm(m, f, 10, 23) << " mm");
}

TEST_CASE("Scotch yoke example: a pin in a slot, the yoke's harmonic travel against the closed form") {
  const Model m = example("scotch_yoke.linkage");
  REQUIRE(m.prismatics().size() == 2);
  // the slot (the crank's pin slides and turns in it) and the yoke's prismatic guide
  CHECK(std::count_if(m.prismatics().begin(), m.prismatics().end(), [](const auto& j) { return j.turns; }) == 1);
  CHECK(m.dof() == 0);  // crank (3) + yoke (3) = revolute 2 + drive 1 + slot 1 + prismatic 2
  const ClosedForm f = [](const std::vector<double>& p, const Eigen::VectorXd& t) {
    const double r = p[0], th0 = p[1], h = p[2];
    Eigen::MatrixXd Y(t.size(), 2);
    for (Eigen::Index k = 0; k < t.size(); ++k) {
      Y(k, 0) = r * std::cos((th0 + 360.0 * t(k)) * M_PI / 180.0);
      Y(k, 1) = -h;
    }
    return Y;
  };
  MESSAGE("Scotch yoke: worst position error " << checkAgainstClosedForm(m, f, 10, 23) << " mm");
}
