// The reader's statements, one function per keyword, and their table; each
// joint kind's statement is read and written here, side by side.
#include <algorithm>
#include <cmath>
#include <sstream>

#include "mechsynth/multibody/format/linkage_reader.hpp"

namespace mechsynth::multibody::linkage_detail {

void Reader::units(Cursor& c) {
  while (!c.done()) {
    const Token& what = c.expectName("length, angle, time or mass");
    const Token& unit = c.expectName("a unit");
    if (what.text == "length") {
      b_.setLengthUnit(unit.text);
    } else if (what.text == "angle") {
      if (unit.text == "deg") angle_scale_ = M_PI / 180.0;
      else if (unit.text == "rad") angle_scale_ = 1.0;
      else c.fail(unit, "angle unit must be deg or rad, found '" + unit.text + "'");
      b_.setAngleUnit(unit.text);
    } else if (what.text == "time") {
      if (unit.text != "s") c.fail(unit, "time unit must be s, found '" + unit.text + "'");
    } else if (what.text != "mass") {
      c.fail(what, "expected length, angle, time or mass, found '" + what.text + "'");
    }
  }
}

void Reader::param(Cursor& c) {
  const Token& name = c.expectName("a parameter name");
  c.expectPunct("=");
  const double nominal = constantExpression(c, "the nominal value");
  const Token& in = c.peek();
  if (!in.isName("in")) c.fail(in, "expected 'in [lower, upper]'" + Cursor::describe(in));
  c.next();
  c.expectPunct("[");
  const AstPtr lo = c.expression();
  c.expectPunct(",");
  const AstPtr hi = c.expression();
  c.expectPunct("]");
  const double lower = constant(*lo, "the lower bound"), upper = constant(*hi, "the upper bound");
  double step = 0.0;
  if (c.peek().isName("step")) {
    c.next();
    step = constantExpression(c, "the grid step");
  }
  c.expectEnd();
  if (!(lower <= upper)) fail(lo->at, "empty range: lower bound above upper bound");
  if (nominal < lower || nominal > upper)
    fail(name.at, "parameter '" + name.text + "' = " + std::to_string(nominal) + " is outside its range [" +
                      std::to_string(lower) + ", " + std::to_string(upper) + "]");
  if (step < 0.0) fail(name.at, "negative grid step");
  params_[name.text] = b_.addParameter(name.text, nominal, lower, upper, step);
}

void Reader::body(Cursor& c) {
  const Token& name = c.expectName("a body name");
  std::vector<PointIndex> pts;
  std::optional<Expr> mass, inertia;
  std::optional<PointExpr> com;
  SourceLocation massAt = name.at;
  while (!c.done()) {
    const Token& t = c.next();
    if (t.isName("mass")) {
      massAt = t.at;
      mass = physical(c, "the mass");
    } else if (t.isName("inertia")) {
      inertia = physical(c, "the inertia");
    } else if (t.isName("com")) {
      const AstPtr e = c.expression();
      com = vector(*e, Scope{}, "the centre of mass");
    } else if (t.kind == Token::Kind::Name) {
      requirePoint(c, t);
      const PointIndex p = resolvePoint(t.text, t.at);
      if (std::find(pts.begin(), pts.end(), p) != pts.end()) c.fail(t, "point '" + t.text + "' listed twice");
      pts.push_back(p);
    } else {
      c.fail(t, "expected a point name, mass, inertia or com" + Cursor::describe(t));
    }
  }
  if (pts.size() < 2)
    fail(name.at, "body '" + name.text + "' has " + std::to_string(pts.size()) +
                      " point(s); it needs at least two (they define its frame)");
  std::optional<MassProperties> mp;
  if (mass || inertia || com) {
    if (!mass || !inertia) fail(massAt, "body '" + name.text + "': give both mass and inertia");
    mp = MassProperties{*mass, *inertia, com};
  }
  bodies_[name.text] = b_.addBody(name.text, pts, mp);
}

template <>
void Reader::joint<RevoluteJoint>(Cursor& c) {
  const Token& at = c.expectName("the joint's point");
  requirePoint(c, at);
  const Token& bi = c.expectName("a body");
  const Token& bj = c.expectName("a second body");
  c.expectEnd();
  const PointIndex p = resolvePoint(at.text, at.at);
  const BodyIndex i = body(bi), j = body(bj);
  auto carries = [&](BodyIndex b, const Token& t) {
    if (b.value == 0) return;
    const auto& pts = b_.bodyPoints(b);
    if (std::find(pts.begin(), pts.end(), p) == pts.end())
      c.fail(t, "body '" + t.text + "' does not carry point '" + at.text + "' (list it on the body's line)");
  };
  carries(i, bi);
  carries(j, bj);
  if (i == j) c.fail(bj, "a revolute joins two different bodies");
  // A joint is named by its point; further joints at the same point get _2, _3, ...
  std::string name = at.text;
  for (int k = 2; joints_.count(name); ++k) name = at.text + "_" + std::to_string(k);
  joints_[name] = b_.addRevolute(name, p, i, j);
  defined_["joint:" + name] = at.at;
}

// gear NAME A B ratio R [carrier C]: B turns R times as fast as A, both
// relative to C (ground unless given).
template <>
void Reader::joint<GearPair>(Cursor& c) {
  const Token& name = c.expectName("a gear name");
  const Token& a = c.expectName("the first gear's body");
  const Token& b = c.expectName("the second gear's body");
  GearPair gear{name.text, body(a), body(b)};
  const Token& ratio = c.expectName("'ratio'");
  if (!ratio.isName("ratio")) c.fail(ratio, "expected 'ratio' after the two bodies, found '" + ratio.text + "'");
  gear.ratio = constantExpression(c, "the gear ratio");
  if (c.peek().isName("carrier")) {
    c.next();
    gear.carrier = body(c.expectName("the carrier's body"));
  }
  c.expectEnd();
  claim("gear", name);
  b_.addJoint(std::move(gear));
}

void Reader::prismatic(Cursor& c) { slide(c, false); }
void Reader::slot(Cursor& c) { slide(c, true); }

// prismatic P GUIDE SLIDER angle EXPR | toward Q: SLIDER slides on GUIDE
// through P along the angle (the file's unit, at t = 0) or toward point Q;
// slot P GUIDE PIN ...: the same axis is a slot of GUIDE in which PIN's
// point P slides and turns.
void Reader::slide(Cursor& c, bool turns) {
  const char* kind = turns ? "slot" : "prismatic";
  const Token& at = c.expectName("the joint's point");
  requirePoint(c, at);
  const Token& bi = c.expectName("the guide body");
  const Token& bj = c.expectName(turns ? "the body of the pin" : "the sliding body");
  const Token& how = c.expectName("'angle' or 'toward'");
  std::optional<Expr> angle;
  PointIndex toward;
  if (how.isName("angle")) {
    const AstPtr e = c.expression();
    angle = toRadians(scalar(*e, Scope{}, "the axis angle"));
  } else if (how.isName("toward")) {
    const Token& q = c.expectName("the point the axis runs toward");
    requirePoint(c, q);
    if (q.text == at.text) c.fail(q, "the axis runs from '" + at.text + "' toward another point");
    toward = resolvePoint(q.text, q.at);
  } else {
    c.fail(how, "expected 'angle' or 'toward' after the bodies, found '" + how.text + "'");
  }
  c.expectEnd();
  const PointIndex p = resolvePoint(at.text, at.at);
  const BodyIndex i = body(bi), j = body(bj);
  if (i == j) c.fail(bj, std::string("a ") + kind + " joint joins two different bodies");
  if (j.value != 0) {
    const auto& pts = b_.bodyPoints(j);
    if (std::find(pts.begin(), pts.end(), p) == pts.end())
      c.fail(bj, std::string(turns ? "the pin's body '" : "the sliding body '") + bj.text + "' does not carry point '" +
                     at.text + "' (list it on the body's line)");
  }
  std::string name = at.text;
  for (int k = 2; prismatics_.count(name); ++k) name = at.text + "_" + std::to_string(k);
  prismatics_[name] = turns ? b_.addPinInSlot(name, p, i, j, angle, toward) : b_.addPrismatic(name, p, i, j, angle, toward);
  defined_["prismatic:" + name] = at.at;
}

// `KEYWORD = EXPR(t)` to the statement's end: a law in t (an angle's in
// radians), refused where it is not finite at t = 0 (a division by t, a
// square root of a negative).
MotionLaw Reader::driveLaw(Cursor& c, const char* keyword, bool angle) {
  c.expectKeyword(keyword);
  c.expectPunct("=");
  const AstPtr law = c.expression();
  c.expectEnd();
  const Expr f = scalar(*law, Scope{true, false, false}, "the drive law");
  MotionLaw m = MotionLaw::expression(angle ? toRadians(f) : f);
  if (!std::isfinite(m.derivative(0, 0.0)) || !std::isfinite(m.derivative(2, 0.0)))
    fail(law->at, "the drive law is not finite at t = 0");
  return m;
}

void Reader::drive(Cursor& c) {
  const Token& first = c.expectName("a body, 'revolute', 'prismatic' or 'slot'");
  std::string name = first.text;
  bool joint = false;
  const Token* target = &first;
  if (first.isName("prismatic") || first.isName("slot")) {
    target = &c.expectName("the driven joint's point");
    name = target->text;
    const MotionLaw m = driveLaw(c, "distance", false);
    b_.addSlideDriver(name, named(c, *target, prismatics_, first.isName("slot") ? "slot" : "prismatic joint"), m);
    defined_["driver:" + name] = target->at;
    return;
  }
  if (first.isName("revolute")) {
    joint = true;
    target = &c.expectName("the driven joint's point");
    name = target->text;
  }
  const MotionLaw m = driveLaw(c, "angle", true);
  if (joint) {
    b_.addJointAngleDriver(name, named(c, *target, joints_, "revolute"), m);
    defined_["driver:" + name] = target->at;
  } else {
    const BodyIndex bi = body(first);
    if (bi.value == 0) c.fail(first, "ground cannot be driven");
    b_.addBodyAngleDriver(name, bi, m);
    defined_["driver:" + name] = first.at;
  }
}

void Reader::spring(Cursor& c) {
  SpringDamper s;
  const Token& name = c.expectName("a spring name");
  s.name = name.text;
  auto end = [&](PointIndex& p, BodyIndex& bd) {
    const Token& pt = c.expectName("a point");
    c.expectPunct("@");
    const Token& bt = c.expectName("a body");
    requirePoint(c, pt);
    p = resolvePoint(pt.text, pt.at);
    bd = body(bt);
    if (bd.value != 0) {
      const auto& pts = b_.bodyPoints(bd);
      if (std::find(pts.begin(), pts.end(), p) == pts.end())
        c.fail(pt, "body '" + bt.text + "' does not carry point '" + pt.text + "'");
    }
  };
  end(s.a, s.body_a);
  end(s.b, s.body_b);
  bool stiff = false;
  while (!c.done()) {
    const Token& k = c.next();
    if (k.isName("stiffness")) {
      s.stiffness = physical(c, "the stiffness");
      stiff = true;
    } else if (k.isName("damping")) {
      s.damping = physical(c, "the damping");
    } else if (k.isName("length")) {
      const AstPtr e = c.expression();
      s.free_length = scalar(*e, Scope{}, "the free length");
    } else {
      c.fail(k, "expected stiffness, damping or length" + Cursor::describe(k));
    }
  }
  if (!stiff) fail(name.at, "spring '" + name.text + "' needs a stiffness");
  defined_["force:" + s.name] = name.at;
  b_.addSpringDamper(s);
}

void Reader::torque(Cursor& c) {
  const Token& name = c.expectName("a torque name");
  const Token& bt = c.expectName("a body");
  const Expr value = physical(c, "the torque");
  c.expectEnd();
  const BodyIndex bi = body(bt);
  if (bi.value == 0) c.fail(bt, "a torque acts on a moving body");
  defined_["force:" + name.text] = name.at;
  b_.addTorque(name.text, bi, value);
}

void Reader::gravity(Cursor& c) {
  const AstPtr e = c.expression();
  c.expectEnd();
  const PointExpr g = vector(*e, Scope{false, true, false}, "gravity");
  if (g.x.isConstant() && g.y.isConstant()) {
    const Eigen::Vector2d gv(g.x.eval<double>(std::span<const double>()), g.y.eval<double>(std::span<const double>()));
    if (!gv.allFinite()) fail(e->at, "gravity is not a finite vector");
  }
  b_.setGravity(g);
}

// force NAME P@BODY (fx, fy) [in world | in body]: a constant force at a
// point of a moving body, fixed in the world's axes (the default) or the body's.
void Reader::force(Cursor& c) {
  const Token& name = c.expectName("a force name");
  PointForce f;
  f.name = name.text;
  const Token& pt = c.expectName("the point the force acts at");
  c.expectPunct("@");
  const Token& bt = c.expectName("a body");
  requirePoint(c, pt);
  f.at = resolvePoint(pt.text, pt.at);
  f.body = body(bt);
  if (f.body.value == 0) c.fail(bt, "a force acts on a moving body");
  const auto& pts = b_.bodyPoints(f.body);
  if (std::find(pts.begin(), pts.end(), f.at) == pts.end())
    c.fail(pt, "body '" + bt.text + "' does not carry point '" + pt.text + "'");
  const AstPtr e = c.expression();
  f.value = vector(*e, Scope{false, true, false}, "the force");
  if (!c.done()) {
    c.expectKeyword("in");
    const Token& frame = c.expectName("'world' or 'body'");
    if (!frame.isName("world") && !frame.isName("body"))
      c.fail(frame, "expected 'world' or 'body', found '" + frame.text + "'");
    f.in_body_frame = frame.isName("body");
  }
  c.expectEnd();
  defined_["force:" + name.text] = name.at;
  b_.addPointForce(std::move(f));
}

// initial BODY rate = EXPR | initial revolute P rate = EXPR | initial
// prismatic P rate = EXPR: a rate at t0 of a dynamic analysis, in the file's
// angle unit per second (a prismatic's: length unit per second).
void Reader::initial(Cursor& c) {
  const Token& first = c.expectName("a body, 'revolute', 'prismatic' or 'slot'");
  InitialRate r;
  const Token* target = &first;
  std::string subject;
  if (first.isName("revolute") || first.isName("prismatic") || first.isName("slot")) {
    target = &c.expectName("the joint's point");
    if (first.isName("revolute")) {
      r.kind = Driver::Kind::JointAngle;
      r.joint = named(c, *target, joints_, "revolute");
    } else {
      r.kind = Driver::Kind::Slide;
      r.prismatic = named(c, *target, prismatics_, first.isName("slot") ? "slot" : "prismatic joint");
    }
    subject = first.text + " " + target->text;
  } else {
    r.body = body(first);
    if (r.body.value == 0) c.fail(first, "ground has no rate");
    subject = first.text;
  }
  c.expectKeyword("rate");
  c.expectPunct("=");
  const Expr v = physical(c, "the initial rate");
  c.expectEnd();
  r.value = r.kind == Driver::Kind::Slide ? v : toRadians(v);
  if (!rates_set_.insert(subject).second) c.fail(first, "a second initial rate of " + subject);
  defined_["rate:" + std::to_string(rates_set_.size() - 1)] = first.at;
  b_.addInitialRate(std::move(r));
}

void Reader::simulate(Cursor& c) {
  const Token& kw = c.peek();
  if (span_set_) c.fail(kw, "a second 'simulate' statement");
  c.expectKeyword("t");
  c.expectPunct("=");
  const double t0 = constantExpression(c, "the start time");
  c.expectPunct("..");
  const AstPtr e1 = c.expression();
  const double t1 = constant(*e1, "the end time");
  c.expectKeyword("samples");
  const Token& n = c.next();
  if (n.kind != Token::Kind::Number || n.number != std::floor(n.number) || n.number < 2 || n.number > 1e7)
    c.fail(n, "samples must be a whole number from 2 to 10000000" + Cursor::describe(n));
  c.expectEnd();
  if (!(t1 > t0)) fail(e1->at, "the end time must be after the start time");
  b_.setSpan({t0, t1, static_cast<int>(n.number)});
  span_set_ = true;
}

void Reader::output(Cursor& c) {
  if (c.done()) c.fail(c.peek(), "expected at least one point after 'output'");
  while (!c.done()) {
    const Token& t = c.expectName("a point");
    requirePoint(c, t);
    b_.addOutput(resolvePoint(t.text, t.at));
  }
}

const std::vector<Reader::StatementKind>& Reader::statements() {
  static const std::vector<StatementKind> table = {
      {"units", &Reader::units},
      {"param", &Reader::param},
      {"body", &Reader::body},
      {"revolute", &Reader::joint<RevoluteJoint>},
      {"prismatic", &Reader::prismatic},
      {"slot", &Reader::slot},
      {"gear", &Reader::joint<GearPair>},
      {"drive", &Reader::drive},
      {"spring", &Reader::spring},
      {"torque", &Reader::torque},
      {"gravity", &Reader::gravity},
      {"force", &Reader::force},
      {"initial", &Reader::initial},
      {"simulate", &Reader::simulate},
      {"output", &Reader::output}};
  return table;
}

namespace {

// Each joint kind's statement, as its reader above reads it.
std::string jointStatement(const Model& m, const RevoluteJoint& j, const ExprNames&) {
  // a joint is named by its point
  const auto& bodies = m.bodies();
  return "revolute " + m.points()[j.at.u()].name + ' ' + bodies[j.i.u()].name + ' ' + bodies[j.j.u()].name;
}

std::string jointStatement(const Model& m, const PrismaticJoint& j, const ExprNames& names) {
  const auto& bodies = m.bodies();
  std::string s = std::string(j.kind()) + ' ' + m.points()[j.at.u()].name + ' ' + bodies[j.i.u()].name + ' ' +
                  bodies[j.j.u()].name;
  if (j.angle) s += " angle " + j.angle->toString(names.parameters, names.points);
  else s += " toward " + m.points()[j.toward.u()].name;
  return s;
}

std::string jointStatement(const Model& m, const GearPair& g, const ExprNames&) {
  const auto& bodies = m.bodies();
  std::ostringstream os;
  os.precision(17);
  os << "gear " << g.name << ' ' << bodies[g.a.u()].name << ' ' << bodies[g.b.u()].name << " ratio " << g.ratio;
  if (g.carrier.value != 0) os << " carrier " << bodies[g.carrier.u()].name;
  return os.str();
}

}  // namespace

std::string jointStatements(const Model& m, const ExprNames& names) {
  std::string out;
  JointKinds::forEach([&](auto kind) {
    for (const auto& j : m.joints<typename decltype(kind)::type>()) out += jointStatement(m, j, names) + '\n';
  });
  return out;
}

}  // namespace mechsynth::multibody::linkage_detail
