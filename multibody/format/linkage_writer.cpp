// Writes a Model as linkage text. Angles are written in radians and every
// point as an expression of the parameters, so reading the text back gives
// the same model.
#include <sstream>

#include "mechsynth/multibody/format/linkage_format.hpp"
#include "mechsynth/multibody/format/linkage_reader.hpp"

namespace mechsynth::multibody {

namespace {

std::string number(double x) {
  std::ostringstream os;
  os.precision(17);
  os << x;
  return os.str();
}

std::string law(const MotionLaw& m) {
  const std::vector<std::string> t{"t"};
  switch (m.kind) {
    case MotionLaw::Kind::ConstantSpeed: return number(m.c[0]) + " * t";
    case MotionLaw::Kind::Polynomial: {
      std::string s;
      for (size_t k = 0; k < m.c.size(); ++k) {
        if (k) s += " + ";
        s += number(m.c[k]);
        for (size_t j = 0; j < k; ++j) s += " * t";
      }
      return s.empty() ? "0" : s;
    }
    case MotionLaw::Kind::Harmonic:
      return number(m.c[0]) + " * sin(" + number(m.c[1]) + " * t + " + number(m.c[2]) + ")";
    case MotionLaw::Kind::Expression: return m.f->toString(t);
  }
  return "0";
}

// What a driver or an initial rate acts on, as the format names it: a body,
// or a joint by its keyword and point ("revolute A", "slot B").
std::string drivenName(const Model& m, Driver::Kind kind, BodyIndex body, JointIndex joint, PrismaticIndex slide) {
  if (kind == Driver::Kind::BodyAngle) return m.bodies()[body.u()].name;
  if (kind == Driver::Kind::JointAngle) return "revolute " + m.points()[m.joints()[joint.u()].at.u()].name;
  const PrismaticJoint& j = m.prismatics()[slide.u()];
  return std::string(j.kind()) + ' ' + m.points()[j.at.u()].name;
}

// The springs, torques, forces, gravity and initial rates.
void writeForces(std::ostringstream& os, const Model& m, const linkage_detail::ExprNames& names) {
  const auto& bodies = m.bodies();
  // Physical values are expressions of the parameters alone.
  auto value = [&](const Expr& e) { return e.toString(names.parameters); };
  auto pair = [&](const PointExpr& e) { return "(" + value(e.x) + ", " + value(e.y) + ")"; };
  for (const auto& s : m.springs()) {
    os << "spring " << s.name << ' ' << m.points()[s.a.u()].name << '@' << bodies[s.body_a.u()].name << ' '
       << m.points()[s.b.u()].name << '@' << bodies[s.body_b.u()].name << " stiffness " << value(s.stiffness);
    if (!s.damping.isConstant() || s.damping.eval<double>(std::span<const double>()) != 0.0)
      os << " damping " << value(s.damping);
    if (s.free_length) os << " length " << s.free_length->toString(names.parameters, names.points);
    os << '\n';
  }
  for (const auto& t : m.torques()) os << "torque " << t.name << ' ' << bodies[t.body.u()].name << ' ' << value(t.value) << '\n';
  for (const auto& f : m.forces())
    os << "force " << f.name << ' ' << m.points()[f.at.u()].name << '@' << bodies[f.body.u()].name << ' ' << pair(f.value)
       << (f.in_body_frame ? " in body" : "") << '\n';
  if (m.hasGravity()) os << "gravity " << pair(m.gravity()) << '\n';
  for (const auto& r : m.initialRates())
    os << "initial " << drivenName(m, r.kind, r.body, r.joint, r.prismatic) << " rate = " << value(r.value) << '\n';
}

}  // namespace

std::string writeLinkage(const Model& m, std::span<const double> p) {
  const std::vector<std::string> names = m.parameterNames();
  std::ostringstream os;
  os << "# written by mechsynth\n";
  os << "units length " << m.lengthUnit() << "  angle rad  time s\n\n";
  for (size_t k = 0; k < m.parameters().size(); ++k) {
    const auto& q = m.parameters()[k];
    const double v = p.empty() ? q.nominal : p[k];
    os << "param " << q.name << " = " << number(v) << " in [" << number(q.lower) << ", " << number(q.upper) << "]";
    if (q.step > 0) os << " step " << number(q.step);
    os << '\n';
  }
  os << '\n';
  // Points refer to other points by name (P.x, P.y) where they share an
  // expression, so the text stays as small as the model.
  std::vector<std::pair<Expr, std::string>> named;
  for (const auto& pt : m.points()) named.emplace_back(pt.p0.x, pt.name + ".x"), named.emplace_back(pt.p0.y, pt.name + ".y");
  // A point may name only the points written before it: naming a later one
  // (or itself, when its own coordinate appears inside it) could make a cycle.
  auto pointNaming = [&](const PointExpr& e, size_t names_allowed) {
    const std::vector<std::pair<Expr, std::string>> earlier(named.begin(),
                                                            named.begin() + static_cast<std::ptrdiff_t>(names_allowed));
    std::string s(1, '(');  // (appending, not "(" + ...: GCC 12's -Wrestrict false positive, bug 105651)
    s += e.x.toString(names, earlier);
    s += ", ";
    s += e.y.toString(names, earlier);
    s += ')';
    return s;
  };
  auto point = [&](const PointExpr& e) { return pointNaming(e, named.size()); };
  auto value = [&](const Expr& e) { return e.toString(names); };  // a physical value: of the parameters alone
  for (size_t k = 0; k < m.points().size(); ++k)
    os << "point " << m.points()[k].name << " = " << pointNaming(m.points()[k].p0, 2 * k) << '\n';
  os << '\n';
  const auto& bodies = m.bodies();
  for (size_t b = 1; b < bodies.size(); ++b) {
    os << "body " << bodies[b].name;
    for (auto p0 : bodies[b].points) os << ' ' << m.points()[p0.u()].name;
    if (bodies[b].mass) {
      os << " mass " << value(bodies[b].mass->mass) << " inertia " << value(bodies[b].mass->inertia);
      if (bodies[b].mass->com) os << " com " << point(*bodies[b].mass->com);
    }
    os << '\n';
  }
  os << linkage_detail::jointStatements(m, {names, named});
  for (const auto& d : m.drivers())
    os << "drive " << drivenName(m, d.kind, d.body, d.joint, d.prismatic)
       << (d.kind == Driver::Kind::Slide ? " distance = " : " angle = ") << law(d.law) << '\n';
  writeForces(os, m, {names, named});
  os << "simulate t = " << number(m.span().t0) << " .. " << number(m.span().t1) << " samples " << m.span().samples
     << '\n';
  if (!m.outputs().empty()) {
    os << "output";
    for (auto o : m.outputs()) os << ' ' << m.points()[o.u()].name;
    os << '\n';
  }
  return os.str();
}

}  // namespace mechsynth::multibody
