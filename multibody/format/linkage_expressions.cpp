// The reader's expressions (into the model's Expr and PointExpr) and its
// points, each resolved after the points it uses.
#include <algorithm>
#include <cmath>

#include "mechsynth/multibody/format/linkage_reader.hpp"

namespace mechsynth::multibody::linkage_detail {

void Reader::claim(const std::string& kind, const Token& name) {
  // parameters and points share one namespace: both appear in expressions
  const std::string space = (kind == "parameter" || kind == "point") ? "value" : kind;
  const auto it = defined_.find(space + ":" + name.text);
  if (it != defined_.end())
    fail(name.at, "duplicate name '" + name.text + "' (first defined at line " + std::to_string(it->second.line) + ")");
  defined_[space + ":" + name.text] = name.at;
  defined_[kind + ":" + name.text] = name.at;
}

Value Reader::eval(const Ast& a, const Scope& sc, int depth) {
  if (depth > kMaxDepth) fail(a.at, "expression nested too deeply");
  auto sub = [&](size_t k) { return eval(*a.args[k], sc, depth + 1); };
  switch (a.kind) {
    case Ast::Number: return {false, Expr(a.number), {}};
    case Ast::Name: return evalName(a, sc);
    case Ast::Neg: {
      Value v = sub(0);
      if (v.vector) return {true, Expr(), {-v.v.x, -v.v.y}};
      return {false, -v.s, {}};
    }
    case Ast::Member: {
      Value v = sub(0);
      if (!v.vector) fail(a.at, "'." + std::string(1, a.op) + "' needs a point");
      return {false, a.op == 'x' ? v.v.x : v.v.y, {}};
    }
    case Ast::Pair: {
      Value x = sub(0), y = sub(1);
      if (x.vector || y.vector) fail(a.at, "a point's coordinates must be numbers");
      return {true, Expr(), {x.s, y.s}};
    }
    case Ast::Binary: {
      const Value l = sub(0), r = sub(1);  // left first: points resolve in the order written
      return evalBinary(a, l, r);
    }
    case Ast::Call: return evalCall(a, sc, depth);
  }
  fail(a.at, "bad expression");
}

// A name: t, pi, a parameter or a point, where the scope allows it.
Value Reader::evalName(const Ast& a, const Scope& sc) {
  if (a.name == "t") {
    if (!sc.time) fail(a.at, "'t' (time) may only appear in a drive law");
    return {false, Expr::parameter(0), {}};
  }
  if (a.name == "pi") return {false, Expr(M_PI), {}};
  if (auto it = params_.find(a.name); it != params_.end()) {
    if (!sc.params) fail(a.at, "parameter '" + a.name + "' cannot appear here: a constant is needed");
    return {false, it->second, {}};
  }
  if (points_.count(a.name)) {
    if (!sc.points) fail(a.at, "point '" + a.name + "' cannot appear here");
    const PointIndex p = resolvePoint(a.name, a.at);
    return {true, Expr(), b_.point(p)};
  }
  std::vector<std::string> known;
  if (sc.params)
    for (const auto& [n, e] : params_) known.push_back(n);
  if (sc.points)
    for (const auto& [n, e] : points_) known.push_back(n);
  if (sc.time) known.push_back("t");
  fail(a.at, "unknown name '" + a.name + "'" + hint(a.name, known));
}

Value Reader::evalBinary(const Ast& a, const Value& l, const Value& r) const {
  switch (a.op) {
    case '+':
    case '-':
      if (l.vector != r.vector) fail(a.at, std::string("cannot ") + (a.op == '+' ? "add" : "subtract") +
                                               " a point and a number");
      if (l.vector) return {true, Expr(), a.op == '+' ? l.v + r.v : l.v - r.v};
      return {false, a.op == '+' ? l.s + r.s : l.s - r.s, {}};
    case '*':
      if (l.vector && r.vector) fail(a.at, "cannot multiply two points");
      if (l.vector) return {true, Expr(), r.s * l.v};
      if (r.vector) return {true, Expr(), l.s * r.v};
      return {false, l.s * r.s, {}};
    default:  // '/'
      if (r.vector) fail(a.at, "cannot divide by a point");
      if (l.vector) return {true, Expr(), l.v / r.s};
      return {false, l.s / r.s, {}};
  }
}

// A call of one of the format's functions, its arguments checked by kind.
Value Reader::evalCall(const Ast& a, const Scope& sc, int depth) {
  struct Fn {
    const char* name;
    int args;
  };
  static const Fn fns[] = {{"sin", 1}, {"cos", 1},  {"tan", 1},  {"sqrt", 1},  {"atan2", 2},
                           {"hypot", 2}, {"norm", 1}, {"dist", 2}, {"polar", 2}, {"intersect", 5}};
  const Fn* fn = nullptr;
  for (const auto& f : fns)
    if (a.name == f.name) fn = &f;
  if (!fn) {
    std::vector<std::string> names;
    for (const auto& f : fns) names.emplace_back(f.name);
    fail(a.at, "unknown function '" + a.name + "'" + hint(a.name, names));
  }
  if (static_cast<int>(a.args.size()) != fn->args)
    fail(a.at, "'" + a.name + "' takes " + std::to_string(fn->args) + " argument(s), given " +
                   std::to_string(a.args.size()));
  std::vector<Value> v;
  for (size_t k = 0; k < a.args.size(); ++k) v.push_back(eval(*a.args[k], sc, depth + 1));
  auto needScalar = [&](size_t k) {
    if (v[k].vector) fail(a.args[k]->at, "'" + a.name + "' needs a number here, found a point");
    return v[k].s;
  };
  auto needVector = [&](size_t k) {
    if (!v[k].vector) fail(a.args[k]->at, "'" + a.name + "' needs a point here, found a number");
    return v[k].v;
  };
  const std::string& f = a.name;
  if (f == "sin") return {false, sin(toRadians(needScalar(0))), {}};
  if (f == "cos") return {false, cos(toRadians(needScalar(0))), {}};
  if (f == "tan") return {false, tan(toRadians(needScalar(0))), {}};
  if (f == "sqrt") return {false, sqrt(needScalar(0)), {}};
  if (f == "atan2") return {false, fromRadians(atan2(needScalar(0), needScalar(1))), {}};
  if (f == "hypot") return {false, hypot(needScalar(0), needScalar(1)), {}};
  if (f == "norm") {
    const PointExpr p = needVector(0);
    return {false, hypot(p.x, p.y), {}};
  }
  if (f == "dist") {
    const PointExpr d = needVector(0) - needVector(1);
    return {false, hypot(d.x, d.y), {}};
  }
  if (f == "intersect") {
    // intersect(P, a, Q, b, side): |X - P| = a, |X - Q| = b, left of P -> Q for side > 0
    const PointExpr P = needVector(0), Q = needVector(2);
    const Expr ra = needScalar(1), rb = needScalar(3), side = needScalar(4);
    const PointExpr d = Q - P;
    const Expr L = hypot(d.x, d.y);
    const Expr k = (ra * ra - rb * rb + L * L) / (Expr(2.0) * L);
    const Expr h = sqrt(ra * ra - k * k);
    const Expr sgn = side / sqrt(side * side);
    return {true, Expr(), {P.x + (k * d.x - sgn * h * d.y) / L, P.y + (k * d.y + sgn * h * d.x) / L}};
  }
  // polar(r, angle)
  const Expr r = needScalar(0), ang = toRadians(needScalar(1));
  return {true, Expr(), {r * cos(ang), r * sin(ang)}};
}

void Reader::resolvePointsInOrder() {
  // The points each point's expression names, left to right, where they are named.
  std::map<std::string, std::vector<std::pair<std::string, SourceLocation>>> uses;
  for (const auto& [name, pp] : points_) {
    auto& u = uses[name];
    std::vector<const Ast*> todo{pp.ast.get()};
    while (!todo.empty()) {
      const Ast* a = todo.back();
      todo.pop_back();
      if (a->kind == Ast::Name && !params_.count(a->name) && points_.count(a->name)) u.emplace_back(a->name, a->at);
      for (auto it = a->args.rbegin(); it != a->args.rend(); ++it) todo.push_back(it->get());
    }
  }
  std::map<std::string, int> mark;  // 1 on the current path, 2 resolved
  for (const auto& first : point_order_) {
    if (mark[first] == 2) continue;
    std::vector<std::pair<const std::string*, size_t>> path{{&first, 0}};
    mark[first] = 1;
    while (!path.empty()) {
      const std::string& name = *path.back().first;
      const auto& u = uses.at(name);
      if (path.back().second < u.size()) {
        const auto& [next, at] = u[path.back().second++];
        int& m = mark[next];
        if (m == 1) fail(at, "point '" + next + "' is defined in terms of itself");
        if (m == 0) m = 1, path.emplace_back(&next, 0);
        continue;
      }
      resolvePoint(name, points_.at(name).stmt->tokens[1].at);  // what it uses is resolved: no recursion
      mark[name] = 2;
      path.pop_back();
    }
  }
}

PointIndex Reader::resolvePoint(const std::string& name, SourceLocation usedAt) {
  auto& pp = points_.at(name);
  if (pp.state == 2) return pp.index;
  if (pp.state == 1) fail(usedAt, "point '" + name + "' is defined in terms of itself");
  pp.state = 1;
  const PointExpr p = vector(*pp.ast, Scope{}, ("point '" + name + "'").c_str());
  pp.index = b_.addPoint(name, p);
  pp.state = 2;
  return pp.index;
}

BodyIndex Reader::body(const Token& t) const {
  if (t.text == "ground") return kGround;
  if (auto it = bodies_.find(t.text); it != bodies_.end()) return it->second;
  std::vector<std::string> known = body_names_;
  known.push_back("ground");
  throw LinkageError(file_, t.at, "unknown body '" + t.text + "'" + hint(t.text, known));
}

}  // namespace mechsynth::multibody::linkage_detail
