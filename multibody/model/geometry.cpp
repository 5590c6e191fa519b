#include "mechsynth/multibody/model/geometry.hpp"

#include <cmath>
#include <type_traits>

#include "mechsynth/multibody/model/dual_math.hpp"

namespace mechsynth::multibody {

namespace {
double value(double x) { return x; }
template <class D>
double value(const Eigen::AutoDiffScalar<D>& x) { return x.value(); }
}  // namespace

// The physical values (the tape's last outputs), the mass matrix's diagonal
// from them, and the checks that keep the equations meaningful: a body's mass
// and inertia positive, a spring's stiffness and damping not negative.
template <class S>
void physicalValues(const Model& model, const S* values, const S& zero, GeometryT<S>& g) {
  const PhysicalLayout& l = model.physicalLayout();
  g.physical.resize(static_cast<size_t>(l.size), zero);
  for (int k = 0; k < l.size; ++k) g.physical[static_cast<size_t>(k)] = values[k] + zero;  // one gradient size for all
  auto fail = [&](const std::string& why, const std::string& subject) {
    if (!g.degenerate.empty()) return;
    g.degenerate = why;
    g.degenerate_subject = subject;
  };
  const auto& bodies = model.bodies();
  g.mass.setConstant(model.nq(), zero);
  for (size_t b = 1; b < bodies.size(); ++b) {
    if (!bodies[b].mass) continue;
    const int mb = static_cast<int>(b - 1);
    const S& m = g.physical[static_cast<size_t>(PhysicalLayout::mass(mb))];
    const S& J = g.physical[static_cast<size_t>(PhysicalLayout::inertia(mb))];
    if (!(value(m) > 0.0) || !(value(J) > 0.0))
      fail("body '" + bodies[b].name + "': mass " + std::to_string(value(m)) + " and inertia " +
               std::to_string(value(J)) + " must be positive",
           "body:" + bodies[b].name);
    g.mass(3 * mb) = m;
    g.mass(3 * mb + 1) = m;
    g.mass(3 * mb + 2) = J;
  }
  for (size_t k = 0; k < model.springs().size(); ++k) {
    const double kv = value(g.physical[static_cast<size_t>(l.stiffness(static_cast<int>(k)))]);
    const double cv = value(g.physical[static_cast<size_t>(l.damping(static_cast<int>(k)))]);
    if (!(kv >= 0.0) || !(cv >= 0.0))
      fail("spring '" + model.springs()[k].name + "': stiffness " + std::to_string(kv) + " and damping " +
               std::to_string(cv) + " must not be negative",
           "force:" + model.springs()[k].name);
  }
  for (int k = 0; k < l.size; ++k)
    if (!std::isfinite(value(g.physical[static_cast<size_t>(k)])))
      fail("a physical value (mass, force, rate ...) is not finite", "");
}

// Each slide joint's unit axis in its guide's frame and its slider's angle
// relative to the guide at t = 0, the given angles read from `values` from
// `next` on; returns where the values after them begin.
template <class S>
size_t slideAxes(const Model& model, const S* values, size_t next, const std::vector<Vec2<S>>& world,
                 const std::vector<S>& angle, const S& zero, GeometryT<S>& g) {
  using std::cos, std::sin;
  for (const auto& pj : model.prismatics()) {
    Vec2<S> w;
    if (pj.angle) {
      const S a = values[next++];
      w = Vec2<S>(cos(a), sin(a));
    } else {
      const Vec2<S> d = world[pj.toward.u()] - world[pj.at.u()];
      const S L = hypotOf(d.x(), d.y());
      if (!(value(L) > 0.0) && g.degenerate.empty()) {
        g.degenerate = std::string(pj.kind()) + " '" + pj.name + "': its axis points '" + model.points()[pj.at.u()].name + "' and '" +
                       model.points()[pj.toward.u()].name + "' coincide";
        g.degenerate_subject = std::string(PrismaticJoint::kSubject) + ":" + pj.name;
      }
      w = value(L) > 0.0 ? Vec2<S>(d / L) : Vec2<S>(S(1.0) + zero, zero);
    }
    const S c = cos(angle[pj.i.u()]), sn = sin(angle[pj.i.u()]);
    g.axis.emplace_back(c * w.x() + sn * w.y(), -sn * w.x() + c * w.y());  // A_i^T w
    g.slide_angle.push_back(S(angle[pj.j.u()] - angle[pj.i.u()]));
  }
  return next;
}

template <class S>
GeometryT<S> evaluateGeometry(const Model& model, std::span<const S> p) {
  using std::cos, std::sin, std::sqrt;
  GeometryT<S> g;
  const auto& bodies = model.bodies();
  // One pass over the compiled geometry: points, frame origins, free lengths.
  const ExprTape& tape = model.geometryTape();
  thread_local std::vector<S> work, values;
  values.resize(tape.outputs());
  tape.eval<S>(p, work, values.data());
  // Every dual carries a gradient of the same size: a constant's is empty,
  // and Eigen's AutoDiff adds gradients of different sizes only in plain
  // operations, not inside the expressions the elements build (an
  // assertion, or reads past the end without one).
  if constexpr (!std::is_same_v<S, double>) {
    const S zero0 = constantLike<S>(0.0, p);
    for (auto& v : values) v = S(v + zero0);
  }
  std::vector<Vec2<S>> world(model.points().size());
  for (size_t k = 0; k < world.size(); ++k) {
    world[k] = Vec2<S>(values[2 * k], values[2 * k + 1]);
    if (g.degenerate.empty() && !(std::isfinite(value(world[k].x())) && std::isfinite(value(world[k].y())))) {
      g.degenerate = "point '" + model.points()[k].name + "' has no real value (an intersection that does not exist?)";
      g.degenerate_subject = "point:" + model.points()[k].name;
    }
  }

  // Body frames: origin, and x axis from the first to the second point.
  const S zero = constantLike<S>(0.0, p);  // ground's frame: a zero gradient, never an empty one
  std::vector<Vec2<S>> origin(bodies.size(), Vec2<S>(zero, zero));
  std::vector<S> angle(bodies.size(), zero);
  g.q0.resize(model.nq());
  for (size_t b = 1; b < bodies.size(); ++b) {
    const Vec2<S> d = world[bodies[b].points[1].u()] - world[bodies[b].points[0].u()];
    if (value(d.x()) == 0.0 && value(d.y()) == 0.0 && g.degenerate.empty()) {
      g.degenerate = "body '" + bodies[b].name + "': its points '" + model.points()[bodies[b].points[0].u()].name +
                     "' and '" + model.points()[bodies[b].points[1].u()].name + "' coincide";
      g.degenerate_subject = "body:" + bodies[b].name;
      angle[b] = zero;
    } else {
      angle[b] = atan2Of(d.y(), d.x());
    }
    const size_t o = 2 * world.size() + 2 * (b - 1);
    origin[b] = Vec2<S>(values[o], values[o + 1]);
    g.q0(3 * static_cast<int>(b - 1) + 0) = origin[b].x();
    g.q0(3 * static_cast<int>(b - 1) + 1) = origin[b].y();
    g.q0(3 * static_cast<int>(b - 1) + 2) = angle[b];
  }
  g.s.reserve(model.attachments().size());
  for (const auto& a : model.attachments()) {
    const Vec2<S> d = world[a.point.u()] - origin[a.body.u()];
    const S c = cos(angle[a.body.u()]), sn = sin(angle[a.body.u()]);
    g.s.emplace_back(c * d.x() + sn * d.y(), -sn * d.x() + c * d.y());  // A(phi)^T d
  }
  for (const auto& drv : model.drivers()) {
    if (drv.kind == Driver::Kind::BodyAngle) {
      g.driver_offset.push_back(angle[drv.body.u()]);
    } else if (drv.kind == Driver::Kind::Slide) {
      g.driver_offset.push_back(zero);  // the slide is zero at t = 0 by construction
    } else {
      const auto& j = model.joints()[drv.joint.u()];
      g.driver_offset.push_back(S(angle[j.j.u()] - angle[j.i.u()]));
    }
  }
  size_t next_length = 2 * world.size() + 2 * (bodies.size() - 1);
  for (const auto& sp : model.springs()) {
    if (sp.free_length) {
      g.free_length.push_back(values[next_length++]);
    } else {
      const Vec2<S> d = world[sp.b.u()] - world[sp.a.u()];
      g.free_length.push_back(hypotOf(d.x(), d.y()));
    }
  }
  next_length = slideAxes(model, values.data(), next_length, world, angle, zero, g);
  physicalValues(model, values.data() + next_length, zero, g);
  return g;
}

template GeometryT<double> evaluateGeometry(const Model&, std::span<const double>);
template GeometryT<Dual> evaluateGeometry(const Model&, std::span<const Dual>);
template GeometryT<InlineDual> evaluateGeometry(const Model&, std::span<const InlineDual>);

namespace {
template <class D>
std::vector<D> seed(std::span<const double> p, const std::vector<int>& sens) {
  const auto ns = static_cast<Eigen::Index>(sens.size());
  std::vector<D> d(p.size());
  for (size_t k = 0; k < p.size(); ++k) d[k] = D(p[k], D::DerType::Zero(ns));
  for (Eigen::Index k = 0; k < ns; ++k) d[static_cast<size_t>(sens[static_cast<size_t>(k)])].derivatives()(k) = 1.0;
  return d;
}

template <class D>
void fillGeometry(const Model& model, std::span<const double> p, Geometry& out) {
  const std::vector<D> pd = seed<D>(p, out.sens);
  const GeometryT<D> gd = evaluateGeometry<D>(model, std::span<const D>(pd));
  const auto ns = static_cast<Eigen::Index>(out.sens.size());
  auto setRow = [ns](Eigen::MatrixXd& m, Eigen::Index r, const D& x) {
    // A dual that never met a parameter carries an empty gradient.
    if (x.derivatives().size() == ns) m.row(r) = x.derivatives().transpose();
    else m.row(r).setZero();
  };
  auto& v = out.value;
  v.degenerate = gd.degenerate;
  v.degenerate_subject = gd.degenerate_subject;
  out.s_p.resize(2 * static_cast<Eigen::Index>(gd.s.size()), ns);
  for (size_t k = 0; k < gd.s.size(); ++k) {
    v.s.emplace_back(gd.s[k].x().value(), gd.s[k].y().value());
    setRow(out.s_p, 2 * static_cast<Eigen::Index>(k), gd.s[k].x());
    setRow(out.s_p, 2 * static_cast<Eigen::Index>(k) + 1, gd.s[k].y());
  }
  out.offset_p.resize(static_cast<Eigen::Index>(gd.driver_offset.size()), ns);
  for (size_t k = 0; k < gd.driver_offset.size(); ++k) {
    v.driver_offset.push_back(gd.driver_offset[k].value());
    setRow(out.offset_p, static_cast<Eigen::Index>(k), gd.driver_offset[k]);
  }
  out.length_p.resize(static_cast<Eigen::Index>(gd.free_length.size()), ns);
  for (size_t k = 0; k < gd.free_length.size(); ++k) {
    v.free_length.push_back(gd.free_length[k].value());
    setRow(out.length_p, static_cast<Eigen::Index>(k), gd.free_length[k]);
  }
  out.axis_p.resize(2 * static_cast<Eigen::Index>(gd.axis.size()), ns);
  out.slide_angle_p.resize(static_cast<Eigen::Index>(gd.axis.size()), ns);
  for (size_t k = 0; k < gd.axis.size(); ++k) {
    v.axis.emplace_back(gd.axis[k].x().value(), gd.axis[k].y().value());
    setRow(out.axis_p, 2 * static_cast<Eigen::Index>(k), gd.axis[k].x());
    setRow(out.axis_p, 2 * static_cast<Eigen::Index>(k) + 1, gd.axis[k].y());
    v.slide_angle.push_back(gd.slide_angle[k].value());
    setRow(out.slide_angle_p, static_cast<Eigen::Index>(k), gd.slide_angle[k]);
  }
  auto column = [&](const auto& from, auto& to, Eigen::MatrixXd& to_p) {
    const auto n = static_cast<Eigen::Index>(from.size());
    to.resize(static_cast<size_t>(n));
    to_p.resize(n, ns);
    for (Eigen::Index k = 0; k < n; ++k) {
      to[static_cast<size_t>(k)] = from[static_cast<size_t>(k)].value();
      setRow(to_p, k, from[static_cast<size_t>(k)]);
    }
  };
  v.q0.resize(gd.q0.size());
  out.q0_p.resize(gd.q0.size(), ns);
  for (Eigen::Index k = 0; k < gd.q0.size(); ++k) {
    v.q0(k) = gd.q0(k).value();
    setRow(out.q0_p, k, gd.q0(k));
  }
  column(gd.mass, v.mass, out.mass_p);
  column(gd.physical, v.physical, out.physical_p);
}
}  // namespace

GeometryT<Dual> dualGeometry(const Geometry& g) {
  const auto& v = g.value;
  auto row = [](const Eigen::MatrixXd& m, Eigen::Index r) { return Eigen::VectorXd(m.row(r).transpose()); };
  GeometryT<Dual> d;
  for (size_t k = 0; k < v.s.size(); ++k) {
    const auto r = 2 * static_cast<Eigen::Index>(k);
    d.s.emplace_back(Dual(v.s[k].x(), row(g.s_p, r)), Dual(v.s[k].y(), row(g.s_p, r + 1)));
  }
  for (size_t k = 0; k < v.driver_offset.size(); ++k)
    d.driver_offset.emplace_back(v.driver_offset[k], row(g.offset_p, static_cast<Eigen::Index>(k)));
  for (size_t k = 0; k < v.free_length.size(); ++k)
    d.free_length.emplace_back(v.free_length[k], row(g.length_p, static_cast<Eigen::Index>(k)));
  for (size_t k = 0; k < v.axis.size(); ++k) {
    const auto r = static_cast<Eigen::Index>(k);
    d.axis.emplace_back(Dual(v.axis[k].x(), row(g.axis_p, 2 * r)), Dual(v.axis[k].y(), row(g.axis_p, 2 * r + 1)));
    d.slide_angle.emplace_back(v.slide_angle[k], row(g.slide_angle_p, r));
  }
  d.q0.resize(v.q0.size());
  for (Eigen::Index k = 0; k < v.q0.size(); ++k) d.q0(k) = Dual(v.q0(k), row(g.q0_p, k));
  d.mass.resize(v.mass.size());
  for (Eigen::Index k = 0; k < v.mass.size(); ++k) d.mass(k) = Dual(v.mass(k), row(g.mass_p, k));
  for (size_t k = 0; k < v.physical.size(); ++k)
    d.physical.emplace_back(v.physical[k], row(g.physical_p, static_cast<Eigen::Index>(k)));
  return d;
}

std::vector<Dual> seedDuals(std::span<const double> p, const std::vector<int>& sens) { return seed<Dual>(p, sens); }

Geometry computeGeometry(const Model& model, std::span<const double> p, const std::vector<int>& sens) {
  Geometry out;
  out.sens = sens;
  if (sens.empty()) out.value = evaluateGeometry<double>(model, p);
  else if (sens.size() <= static_cast<size_t>(kInlineDuals)) fillGeometry<InlineDual>(model, p, out);
  else fillGeometry<Dual>(model, p, out);
  return out;
}

}  // namespace mechsynth::multibody
