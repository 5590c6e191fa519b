// Exact sensitivities for every parameterised linkage: random models of six
// families (random_linkages.hpp), every parameter of each against central
// differences of whole runs; and every expression function's derivative
// against differences, with parameters and constants mixed in its arguments.
#include <doctest/doctest.h>

#include <cmath>
#include <map>
#include <random>

#include "mechsynth/multibody/analysis/derivative_check.hpp"
#include "mechsynth/multibody/model/geometry.hpp"
#include "mechsynth/multibody/model/dual_math.hpp"
#include "mechsynth/multibody/format/linkage_format.hpp"
#include "multibody/random_linkages.hpp"
#include "mechsynth/multibody/integrator/simulator.hpp"

using namespace mechsynth::multibody;
using mechsynth::test::familyName;
using mechsynth::test::kLinkageFamilies;
using mechsynth::test::LinkageFamily;
using mechsynth::test::randomLinkage;

namespace {

struct Drawn {
  std::string text;
  Model model;
};

// The next model of the family that parses, has a parameter and whose
// nominal motion completes; `seed` moves past the draws that did not.
std::optional<Drawn> nextModel(LinkageFamily f, std::uint64_t& seed, int& rejected) {
  for (int tries = 0; tries < 200; ++tries) {
    const std::string text = randomLinkage(f, seed++);
    try {
      Model m = parseLinkage(text, "<random>");
      if (m.np() == 0) continue;
      SimulatorOptions o;
      o.rtol = m.analysis() == Analysis::Kinematic ? 1e-11 : 1e-10;
      if (Simulator(m, o).run(m.nominal()).summary.ok()) return Drawn{text, std::move(m)};
    } catch (const std::exception&) {
    }
    ++rejected;
  }
  return std::nullopt;
}

// `perFamily` models of each family, every parameter of each: the check's
// own bound, and a fixed share of the largest derivative.
int checkRandomLinkages(int perFamily) {
  int pairs = 0;
  std::map<std::string, int> pairsPerFamily;
  for (const LinkageFamily f : kLinkageFamilies) {
    std::uint64_t seed = 1000 * (static_cast<std::uint64_t>(f) + 1);
    int rejected = 0;
    for (int k = 0; k < perFamily; ++k) {
      const auto d = nextModel(f, seed, rejected);
      REQUIRE_MESSAGE(d, std::string(familyName(f)) << ": no simulable model in 200 draws");
      // Dynamic runs at 1e-12. Their differences resolve 2e-6 to 2e-5 of the
      // largest derivative (the checker's bound: integration noise over h),
      // so a fixed 1e-6 there holds by luck of the compiler's rounding; the
      // errors seen are up to 1.6e-6, and 5e-6 is what the reference supports.
      DerivativeCheckOptions dc;
      const bool dynamic = d->model.analysis() == Analysis::Dynamic;
      if (dynamic) dc.rtol = 1e-12;
      const double relative = dynamic ? 5e-6 : 1e-6;
      const DerivativeCheck c = checkDerivatives(d->model, d->model.nominal(), {}, dc);
      INFO(std::string(familyName(f)) << ", seed " << seed - 1 << ":\n" << d->text << c.report());
      CHECK(c.ok());
      for (const auto& q : c.parameters) {
        INFO("parameter " << q.name);
        CHECK(q.completed);
        CHECK(q.max_error <= relative * q.max_derivative);
        ++pairs;
        ++pairsPerFamily[familyName(f)];
      }
    }
    MESSAGE(std::string(familyName(f)) << ": " << pairsPerFamily[familyName(f)] << " pairs, " << rejected << " draws rejected");
  }
  return pairs;
}

}  // namespace

// Ten models a family: 200 s under the sanitizers, so the sanitizer stage
// runs the one-model case below, whose models are these' first (two a
// family took 109 s there, the stage's longest case by twice).
TEST_CASE("random linkages of seven families: every sensitivity against central differences (1e-6, 5e-6 dynamic)" *
          doctest::test_suite("slow")) {
  // 10 models per family and 2.5 to 4 parameters per model give well over
  // 200 (model, parameter) pairs.
  const int pairs = checkRandomLinkages(10);
  CHECK(pairs >= 200);
  MESSAGE(pairs << " (model, parameter) pairs of 70 models");
}

TEST_CASE("random linkages, one of each family: every sensitivity against central differences") {
  CHECK(checkRandomLinkages(1) >= 30);  // 35 pairs of the eight families
}

TEST_CASE("the issue's four-bar: a parameter-free crank and a ground pivot as parameter") {
  const Model m = parseLinkage(R"(
units length mm  angle deg  time s
param a = 150 in [140, 160]
point O1 = (0, 0)
point O2 = (a, 0)
point A  = (0, 40)
point B  = intersect(A, 120, O2, 100, -1)
point P  = (A + B) / 2
body crank O1 A
body coupler A B P
body rocker O2 B
revolute O1 ground crank
revolute A crank coupler
revolute B coupler rocker
revolute O2 rocker ground
drive crank angle = 360 * t
simulate t = 0 .. 1  samples 200
output P
)");
  SimulatorOptions o;
  o.sensitivities = true;
  const SimulationResult r = Simulator(m, o).run(m.nominal());
  REQUIRE(r.summary.ok());
  // At t = 0, by hand: d = O2 - A = (a, -40), L = |d|, B from the intersection.
  const double a = 150, L = std::hypot(a, 40.0), k = (120.0 * 120 - 100.0 * 100 + L * L) / (2 * L);
  const double h = std::sqrt(120.0 * 120 - k * k);
  auto Bof = [&](double av) {
    const double Lv = std::hypot(av, 40.0), kv = (120.0 * 120 - 100.0 * 100 + Lv * Lv) / (2 * Lv);
    const double hv = std::sqrt(120.0 * 120 - kv * kv), dx = av, dy = -40.0;
    return Eigen::Vector2d(0 + (kv * dx + hv * dy) / Lv, 40 + (kv * dy - hv * dx) / Lv);
  };
  (void)h;
  const Eigen::Vector2d dPda = (Bof(a + 1e-6) - Bof(a - 1e-6)) / 2e-6 / 2.0;  // P = (A + B) / 2
  CHECK(r.dpoints[0](0, 0) == doctest::Approx(dPda.x()).epsilon(1e-7));
  CHECK(r.dpoints[0](0, 1) == doctest::Approx(dPda.y()).epsilon(1e-7));
  CHECK(dPda.x() == doctest::Approx(0.333).epsilon(2e-3));  // the issue's hand derivative
  CHECK(dPda.y() == doctest::Approx(0.233).epsilon(2e-3));
  CHECK(checkDerivatives(m, m.nominal()).ok());
}

TEST_CASE("every expression function: dual derivatives against central differences, constants mixed in") {
  // f(x, y) for x and y parameters or constants in every combination.
  using F = Expr (*)(const Expr&, const Expr&);
  const std::pair<const char*, F> fns[] = {
      {"add", [](const Expr& x, const Expr& y) { return x + y; }},
      {"sub", [](const Expr& x, const Expr& y) { return x - y; }},
      {"mul", [](const Expr& x, const Expr& y) { return x * y; }},
      {"div", [](const Expr& x, const Expr& y) { return x / y; }},
      {"neg", [](const Expr& x, const Expr&) { return -x; }},
      {"sin", [](const Expr& x, const Expr&) { return sin(x); }},
      {"cos", [](const Expr& x, const Expr&) { return cos(x); }},
      {"tan", [](const Expr& x, const Expr&) { return tan(x * 0.3); }},
      {"sqrt", [](const Expr& x, const Expr&) { return sqrt(x * x + 0.5); }},
      {"atan2", [](const Expr& x, const Expr& y) { return atan2(x, y); }},
      {"hypot", [](const Expr& x, const Expr& y) { return hypot(x, y); }},
      // the shapes that lost derivatives: sums of products and atan2 of them
      {"sum of products", [](const Expr& x, const Expr& y) { return x * x + y * y; }},
      {"atan2 of products", [](const Expr& x, const Expr& y) { return atan2(x * y - y * y, x * x + y); }},
      {"hypot of differences", [](const Expr& x, const Expr& y) { return hypot(x - 2.0, y - x * 0.0 + 1.0); }},
  };
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> U(-2.0, 2.0);
  int checked = 0;
  for (const auto& [name_, f] : fns) {
    const char* const name = name_;  // clang 14 lambdas capture no structured binding
    for (int trial = 0; trial < 20; ++trial) {
      const double xv = U(rng), yv = U(rng);
      for (int mask = 1; mask < 4; ++mask) {  // x a parameter, y a parameter, or both
        const Expr x = mask & 1 ? Expr::parameter(0) : Expr(xv), y = mask & 2 ? Expr::parameter(1) : Expr(yv);
        const Expr e = f(x, y);
        const std::vector<double> p{xv, yv};
        auto at = [&](double dx, double dy) {
          const std::vector<double> q{xv + dx, yv + dy};
          return e.eval<double>(std::span<const double>(q));
        };
        if (!std::isfinite(at(0, 0)) || std::abs(xv) < 0.2 || std::abs(yv) < 0.2) continue;  // away from poles
        const std::vector<Dual> pd = seedDuals(p, {0, 1});
        const Dual d = e.eval<Dual>(std::span<const Dual>(pd));
        const double hh = 1e-5;
        for (int k = 0; k < 2; ++k) {
          const double fd = k == 0 ? (at(hh, 0) - at(-hh, 0)) / (2 * hh) : (at(0, hh) - at(0, -hh)) / (2 * hh);
          const double exact = d.derivatives().size() > k ? d.derivatives()(k) : 0.0;
          INFO(name << " at (" << xv << ", " << yv << "), mask " << mask << ", d/dp" << k);
          CHECK(exact == doctest::Approx(fd).epsilon(1e-6).scale(1.0));
          ++checked;
        }
      }
    }
  }
  CHECK(checked > 1200);
}

TEST_CASE("atan2Of and hypotOf treat an empty gradient as zero") {
  const InlineDual y(3.0, InlineDual::DerType::Unit(2, 0)), c(4.0);  // c: a constant, empty gradient
  const InlineDual a = atan2Of(y, c), b = atan2Of(c, y), h = hypotOf(c, y);
  REQUIRE(a.derivatives().size() == 2);
  CHECK(a.derivatives()(0) == doctest::Approx(4.0 / 25.0));
  CHECK(b.derivatives()(0) == doctest::Approx(-4.0 / 25.0));
  CHECK(h.derivatives()(0) == doctest::Approx(3.0 / 5.0));
  CHECK(h.derivatives()(1) == 0.0);
}

TEST_CASE("the derivative check fails a deliberately wrong sensitivity and passes the right ones") {
  std::uint64_t seed = 1000;
  int rejected = 0;
  for (const LinkageFamily f : {LinkageFamily::FourBar, LinkageFamily::JansenChain, LinkageFamily::DoublePendulum}) {
    const auto d = nextModel(f, seed, rejected);
    REQUIRE(d);
    SimulatorOptions o;
    o.rtol = 1e-11;  // as the check's own runs
    o.sensitivities = true;
    SimulationResult r = Simulator(d->model, o).run(d->model.nominal());
    REQUIRE(r.summary.ok());
    INFO(d->text);
    CHECK(checkSensitivities(d->model, d->model.nominal(), r).ok());
    // 1e-3 of the largest derivative added at one sample: a small error, and
    // still far above what the differences allow.
    const double big = r.dpoints[0].cwiseAbs().maxCoeff();
    r.dpoints[0](r.dpoints[0].rows() / 2, 0) += 1e-3 * big;
    const DerivativeCheck c = checkSensitivities(d->model, d->model.nominal(), r);
    INFO(c.report());
    CHECK_FALSE(c.ok());
    CHECK_FALSE(c.parameters[0].passed());
    CHECK(c.parameters[0].bound < 5e-4 * big);
    for (size_t k = 1; k < c.parameters.size(); ++k) CHECK(c.parameters[k].passed());
  }
}
