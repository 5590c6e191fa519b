#include "mechsynth/synth/synthesis/cognates.hpp"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>

#include "mechsynth/multibody/builder/model_builder.hpp"
#include "mechsynth/multibody/format/linkage_format.hpp"
#include "mechsynth/multibody/integrator/simulator.hpp"
#include "mechsynth/multibody/model/geometry.hpp"
#include "mechsynth/synth/synthesis/path_defects.hpp"

namespace mechsynth::synth {

namespace {

using multibody::BodyIndex;
using multibody::Expr;
using multibody::MotionLaw;
using multibody::PointExpr;
using multibody::PointIndex;

// Points as complex numbers.
PointExpr times(const PointExpr& a, const PointExpr& b) { return {a.x * b.x - a.y * b.y, a.x * b.y + a.y * b.x}; }
PointExpr over(const PointExpr& a, const PointExpr& b) {
  const Expr n = b.x * b.x + b.y * b.y;
  return {(a.x * b.x + a.y * b.y) / n, (a.y * b.x - a.x * b.y) / n};
}

// -f(t): the same motion as the angle of the other body of a joint.
MotionLaw negated(const MotionLaw& law) {
  if (law.kind == MotionLaw::Kind::Expression) return MotionLaw::expression(-*law.f);
  MotionLaw n = law;
  if (law.kind == MotionLaw::Kind::Harmonic) n.c[0] = -n.c[0];
  else
    for (double& c : n.c) c = -c;
  return n;
}

// One cognate's names, which of its bodies the original's law drives, and what its file says of it.
struct Layout {
  std::string name;
  bool timed;
  std::string names[4];  // the joints: crank's pivot, crank-coupler, coupler-rocker, rocker's pivot
  bool coupler_driven;
  std::string header;
};

// The cognate of layout L as a builder: the original's parameters (at p)
// and points, z and O3, the cognate's two moving pivots, its three bodies
// and four revolutes, driven by the original's law.
multibody::ModelBuilder cognateBuilder(const multibody::Model& m, std::span<const double> p, const FourBarShape& shape,
                                       const Layout& L, const std::string& zName, const std::string& o3Name,
                                       const MotionLaw& law) {
  auto jointPoint = [&](int joint) { return m.joints()[static_cast<size_t>(joint)].at; };
  auto pointOf = [&](PointIndex k) { return m.points()[k.u()].p0; };
  const PointIndex iD = m.outputs().front();
  const PointExpr O1 = pointOf(jointPoint(shape.O1)), O2 = pointOf(jointPoint(shape.O2));
  const PointExpr A = pointOf(jointPoint(shape.A)), B = pointOf(jointPoint(shape.B)), D = pointOf(iD);
  const PointExpr one{1.0, 0.0};
  multibody::ModelBuilder b;
  for (const auto& q : m.parameters()) b.addParameter(q.name, p[static_cast<size_t>(&q - m.parameters().data())], q.lower, q.upper, q.step);
  std::vector<PointIndex> original;
  for (const auto& q : m.points()) original.push_back(b.addPoint(q.name, q.p0));
  const PointIndex iz = b.addPoint(zName, over(D - A, B - A));
  const PointExpr z = b.point(iz);
  const PointIndex iO3 = b.addPoint(o3Name, O1 + times(z, O2 - O1));
  const PointExpr O3 = b.point(iO3);
  PointIndex g1, c1, r1, g2;
  if (L.name == "left") {
    g1 = original[jointPoint(shape.O1).u()], g2 = iO3;
    c1 = b.addPoint(L.names[1], O1 + (D - A));
    r1 = b.addPoint(L.names[2], O3 + times(z, B - O2));
  } else {
    g1 = iO3, g2 = original[jointPoint(shape.O2).u()];
    c1 = b.addPoint(L.names[1], O3 + times(one - z, A - O1));
    r1 = b.addPoint(L.names[2], O2 + times(z - one, B - A));
  }
  const BodyIndex crank = b.addBody("crank", {g1, c1});
  const BodyIndex coupler = b.addBody("coupler", {c1, r1, original[iD.u()]});
  const BodyIndex rocker = b.addBody("rocker", {g2, r1});
  b.addRevolute(L.names[0], g1, multibody::kGround, crank);
  b.addRevolute(L.names[1], c1, crank, coupler);
  b.addRevolute(L.names[2], r1, coupler, rocker);
  b.addRevolute(L.names[3], g2, rocker, multibody::kGround);
  b.addBodyAngleDriver(m.drivers().front().name, L.coupler_driven ? coupler : crank, law);
  b.addOutput(original[iD.u()]);
  b.setSpan(m.span());
  b.setLengthUnit(m.lengthUnit());
  b.setAngleUnit(m.angleUnit());
  return b;
}

}  // namespace

std::vector<Cognate> fourBarCognates(const multibody::Model& m, std::span<const double> p) {
  const auto shape = fourBarShape(m);
  if (!shape || m.analysis() != multibody::Analysis::Kinematic)
    throw std::invalid_argument("cognates need a kinematic four-bar: three moving bodies, four revolutes, a driven "
                                "crank pinned to ground");
  if (m.outputs().empty() || m.attachment(BodyIndex(shape->coupler_body), m.outputs().front()) < 0)
    throw std::invalid_argument("cognates need the output point on the coupler (the curve of a crank's or a "
                                "rocker's point is a circle)");
  auto jointPoint = [&](int joint) { return m.joints()[static_cast<size_t>(joint)].at; };
  const PointIndex iD = m.outputs().front();
  auto pointOf = [&](PointIndex k) { return m.points()[k.u()].p0; };
  const PointExpr O1 = pointOf(jointPoint(shape->O1)), O2 = pointOf(jointPoint(shape->O2));
  const PointExpr A = pointOf(jointPoint(shape->A)), B = pointOf(jointPoint(shape->B)), D = pointOf(iD);
  // the coupler triangle's shape at p: the cognates degenerate where D is A or B
  {
    const auto at = [&](const PointExpr& e) {
      return std::array<double, 2>{e.x.eval<double>(p), e.y.eval<double>(p)};
    };
    const auto a = at(A), b = at(B), d = at(D);
    const double ab = std::hypot(b[0] - a[0], b[1] - a[1]);
    if (std::hypot(d[0] - a[0], d[1] - a[1]) <= 1e-9 * ab || std::hypot(d[0] - b[0], d[1] - b[1]) <= 1e-9 * ab)
      throw std::invalid_argument("the output point is a joint of the coupler: its curve is a circle, traced by "
                                  "the crank or the rocker alone");
  }
  const auto& driver = m.drivers().front();
  const MotionLaw law = crankDriveReversed(m, *shape) ? negated(driver.law) : driver.law;  // the crank's absolute angle

  std::set<std::string> taken;
  for (const auto& q : m.parameters()) taken.insert(q.name);
  for (const auto& q : m.points()) taken.insert(q.name);
  auto fresh = [&](std::string base) {
    while (taken.count(base)) base += "_c";
    taken.insert(base);
    return base;
  };
  const std::string zName = fresh("z"), o3Name = fresh("O3");
  const std::string nO1 = m.points()[jointPoint(shape->O1).u()].name, nO2 = m.points()[jointPoint(shape->O2).u()].name;
  std::vector<Layout> layouts;
  // z and O3 are shared by both; they are added as points first, so the text names them
  layouts.push_back({"left", false, {nO1, fresh("A2"), fresh("C2"), o3Name}, true,
                     "# The left cognate (pivots " + nO1 + " and " + o3Name +
                         "): its coupler turns with the original's crank, driven by the original's law,\n"
                         "# so it traces the original's timed trajectory; its crank turns with the original's "
                         "coupler.\n"});
  layouts.push_back({"right", true, {o3Name, fresh("C3"), fresh("B3"), nO2}, false,
                     "# The right cognate (pivots " + o3Name + " and " + nO2 +
                         "): its crank turns with the original's, driven by the original's law: the cognate\n"
                         "# that keeps the timing.\n"});

  std::vector<Cognate> out;
  for (Layout& L : layouts) {
    const multibody::ModelBuilder b = cognateBuilder(m, p, *shape, L, zName, o3Name, law);
    try {
      Cognate c{L.name, L.timed, b.build(), ""};
      c.text = L.header + "# Its points are expressions of the original's parameters (" + zName +
               ": the coupler triangle's shape (D - A) / (B - A) as a complex number,\n# " + o3Name +
               " the third pivot), so it is the cognate for every parameter set.\n" +
               multibody::writeLinkage(c.model, p);
      out.push_back(std::move(c));
    } catch (const multibody::ModelError& e) {
      throw std::invalid_argument("the " + L.name + " cognate cannot be assembled at these parameters: " +
                                  std::string(e.what()));
    }
  }
  return out;
}

}  // namespace mechsynth::synth

namespace mechsynth::synth {

double traceDeviation(const multibody::Model& a, std::span<const double> pa, const multibody::Model& b,
                      std::span<const double> pb, double rtol, long* reached) {
  multibody::SimulatorOptions o = multibody::SimulatorOptions::outputsOnly();
  o.rtol = rtol;
  const multibody::SimulationResult ra = multibody::Simulator(a, o).run(pa), rb = multibody::Simulator(b, o).run(pb);
  const Eigen::Index n = std::min(ra.points.rows(), rb.points.rows());
  if (reached) *reached = static_cast<long>(n);
  if (n == 0) return 0.0;
  return (ra.points.topLeftCorner(n, 2) - rb.points.topLeftCorner(n, 2)).rowwise().norm().maxCoeff();
}

}  // namespace mechsynth::synth

namespace mechsynth::synth {

std::optional<std::vector<double>> timedCognateInFamily(const multibody::Model& m, std::span<const double> p) {
  std::vector<Cognate> cognates;
  try {
    cognates = fourBarCognates(m, p);
  } catch (const std::invalid_argument&) {
    return std::nullopt;
  }
  const multibody::Model& twin = cognates[1].model;
  const auto shape = *fourBarShape(m);
  auto jointPoint = [](const multibody::Model& model, int joint) { return model.joints()[static_cast<size_t>(joint)].at; };
  // the family's crank pivot, crank pin, rocker pin, rocker pivot and output against the cognate's (joints in its order)
  const std::vector<PointIndex> mine{jointPoint(m, shape.O1), jointPoint(m, shape.A), jointPoint(m, shape.B),
                                     jointPoint(m, shape.O2), m.outputs().front()};
  const std::vector<PointIndex> theirs{jointPoint(twin, 0), jointPoint(twin, 1), jointPoint(twin, 2), jointPoint(twin, 3),
                                       twin.outputs().front()};
  Eigen::VectorXd goal(10);
  for (size_t k = 0; k < theirs.size(); ++k) {
    const auto& e = twin.points()[theirs[k].u()].p0;
    goal(2 * static_cast<Eigen::Index>(k)) = e.x.eval<double>(p), goal(2 * static_cast<Eigen::Index>(k) + 1) = e.y.eval<double>(p);
  }
  std::vector<int> all;
  for (int k = 0; k < m.np(); ++k) all.push_back(k);
  const auto n = static_cast<Eigen::Index>(m.np());
  auto residual = [&](const std::vector<double>& x, Eigen::VectorXd& r, Eigen::MatrixXd* J) {
    const std::vector<multibody::Dual> xd = multibody::seedDuals(x, all);
    r.resize(10);
    if (J) J->setZero(10, n);
    for (size_t k = 0; k < mine.size(); ++k) {
      const auto& e = m.points()[mine[k].u()].p0;
      const multibody::Dual c[2] = {e.x.eval<multibody::Dual>(std::span<const multibody::Dual>(xd)),
                                    e.y.eval<multibody::Dual>(std::span<const multibody::Dual>(xd))};
      for (int a = 0; a < 2; ++a) {
        const Eigen::Index row = 2 * static_cast<Eigen::Index>(k) + a;
        r(row) = c[a].value() - goal(row);
        if (J && c[a].derivatives().size() == n) J->row(row) = c[a].derivatives().transpose();
      }
    }
  };
  // Levenberg-Marquardt on the box from p itself
  std::vector<double> x(p.begin(), p.end()), trial;
  Eigen::VectorXd r, rt;
  Eigen::MatrixXd J;
  residual(x, r, &J);
  double mu = 1e-3;
  for (int it = 0; it < 200 && r.norm() > 1e-13 * m.lengthScale(); ++it) {
    const Eigen::MatrixXd A = J.transpose() * J;
    const Eigen::VectorXd D = A.diagonal().cwiseMax(1e-12 * (A.diagonal().maxCoeff() + 1e-300));
    const Eigen::VectorXd step = (A + mu * Eigen::MatrixXd(D.asDiagonal())).ldlt().solve(-J.transpose() * r);
    trial = x;
    for (Eigen::Index k = 0; k < n; ++k) {
      const auto& q = m.parameters()[static_cast<size_t>(k)];
      trial[static_cast<size_t>(k)] = std::clamp(x[static_cast<size_t>(k)] + step(k), q.lower, q.upper);
    }
    residual(trial, rt, nullptr);
    if (std::isfinite(rt.norm()) && rt.norm() < r.norm()) {
      x = trial;
      residual(x, r, &J);
      mu = std::max(mu * 0.2, 1e-15);
    } else if ((mu *= 8) > 1e15) {
      break;
    }
  }
  if (!(r.cwiseAbs().maxCoeff() <= 1e-9 * m.lengthScale())) return std::nullopt;
  return x;
}

}  // namespace mechsynth::synth
