// The prismatic joint's, the pin-in-slot joint's and the linear driver's
// blocks against central differences, on seeded models where the guide is
// ground and where it is a turning body, the axis given by an angle
// parameter or by a second point:
// Phi_q, (Phi_q v)_q and gamma, (Phi_q^T lambda)_q, the parameter derivatives
// through the geometry and the batched sensitivity residual.
#include "element_checks.hpp"

#include "mechsynth/multibody/builder/model_builder.hpp"
#include "mechsynth/multibody/elements/linear_driver.hpp"
#include "mechsynth/multibody/elements/prismatic_joint.hpp"

using namespace mechsynth;
using namespace mechsynth::multibody;

namespace {

// A slider on a guide: the guide is ground (axis at an angle parameter) or a
// body turning about O2 (axis toward its second point G); a linear driver
// moves the slider, an angle driver the guide. With `pin`, the slider's
// point is a pin in a slot of the guide and a third driver turns it.
// Seeded positions.
Model sliderOnGuide(bool moving_guide, std::uint64_t seed, bool pin = false) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  ModelBuilder b;
  const Expr bx = b.addParameter("bx", 80 + 20 * u(rng), 0, 200), by = b.addParameter("by", 30 + 20 * u(rng), 0, 200);
  const Expr alpha = b.addParameter("alpha", 0.3 + 0.2 * u(rng), -1, 1);
  const Expr gx = b.addParameter("gx", 150 + 20 * u(rng), 0, 300);
  const PointIndex B = b.addPoint("B", {bx, by});
  const PointIndex C = b.addPoint("C", {bx + 30.0, by + 10.0 * u(rng)});
  BodyIndex guide = kGround;
  PrismaticIndex pj;
  if (moving_guide) {
    const PointIndex O2 = b.addPoint("O2", {0.0, 0.0});
    const PointIndex G = b.addPoint("G", {gx, 0.5 * by + 5.0});
    guide = b.addBody("guide", {O2, G});
    b.addRevolute("O2", O2, kGround, guide);
    b.addBodyAngleDriver("turn", guide, MotionLaw::harmonic(0.3, 5.0, 0.2));
    const BodyIndex slider = b.addBody("slider", {B, C});
    pj = pin ? b.addPinInSlot("slide", B, guide, slider, std::nullopt, G)
             : b.addPrismatic("slide", B, guide, slider, std::nullopt, G);
    if (pin) b.addBodyAngleDriver("spin", slider, MotionLaw::harmonic(0.5, 3.0, 0.1));
  } else {
    const BodyIndex slider = b.addBody("slider", {B, C});
    pj = pin ? b.addPinInSlot("slide", B, kGround, slider, alpha) : b.addPrismatic("slide", B, kGround, slider, alpha);
    if (pin) b.addBodyAngleDriver("spin", slider, MotionLaw::harmonic(0.5, 3.0, 0.1));
  }
  b.addSlideDriver("push", pj, MotionLaw::polynomial({0.0, 40.0, -25.0}));
  b.addOutput(C);
  return b.build();
}

}  // namespace

TEST_CASE("prismatic joint and linear driver: every block against central differences, fixed and turning guides") {
  for (std::uint64_t seed = 1; seed <= 6; ++seed)
    for (bool moving : {false, true}) {
      CAPTURE(seed);
      CAPTURE(moving);
      const Model m = sliderOnGuide(moving, seed);
      std::mt19937_64 rng(seed);
      const PrismaticConstraint pj(m, m.prismatics()[0], 0, m.prismaticRow(PrismaticIndex(0)));
      CHECK(pj.bi() == (moving ? 0 : -1));
      CHECK(test::elementWorstError(m, pj, rng, 0.4) < 1e-7);
      const auto slide = static_cast<size_t>(m.drivers().size() - 1);
      const LinearDriverConstraint ld(m, m.drivers()[slide], static_cast<int>(slide), m.driverRow(DriverIndex(static_cast<int>(slide))));
      CHECK(test::elementWorstError(m, ld, rng, 0.4) < 1e-7);
    }
}

TEST_CASE("pin-in-slot joint: one row, every block against central differences, fixed and turning slots") {
  for (std::uint64_t seed = 1; seed <= 6; ++seed)
    for (bool moving : {false, true}) {
      CAPTURE(seed);
      CAPTURE(moving);
      const Model m = sliderOnGuide(moving, seed, true);
      REQUIRE(m.prismatics()[0].turns);
      CHECK(m.nc() == (moving ? 6 : 3));  // no lock row: the pin turns
      std::mt19937_64 rng(seed);
      const PrismaticConstraint slot(m, m.prismatics()[0], 0, m.prismaticRow(PrismaticIndex(0)));
      CHECK(slot.rows() == 1);
      CHECK(slot.acrossRow() == slot.row);
      CHECK(m.constraintName(slot.row) == "slot 'slide' (across the axis)");
      CHECK(test::elementWorstError(m, slot, rng, 0.4) < 1e-7);
      const auto slide = static_cast<size_t>(m.drivers().size() - 1);  // the push, added last
      const LinearDriverConstraint ld(m, m.drivers()[slide], static_cast<int>(slide), m.driverRow(DriverIndex(static_cast<int>(slide))));
      CHECK(test::elementWorstError(m, ld, rng, 0.4) < 1e-7);
    }
}
