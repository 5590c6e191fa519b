// Reads the linkage text format into a Model.
//
// One statement per line, in any order: units, param, point, body, revolute,
// drive, spring, torque, gravity, simulate, output. Points are expressions of
// parameters and other points and are resolved on demand (a cycle is an
// error), so a point may be used before the line that defines it. Every
// error is a LinkageError at the token it concerns, with the nearest known
// name as a hint where one helps. The parser never recurses deeper than a
// fixed bound and never allocates more than a constant times the input.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>

#include "multibody/format/linkage_format.hpp"

#include "multibody/builder/model_builder.hpp"
#include "common/bounded_read.hpp"

namespace mechsynth::multibody {

std::string nearestName(const std::string& name, const std::vector<std::string>& candidates) {
  auto distance = [](const std::string& a, const std::string& b) {
    std::vector<size_t> prev(b.size() + 1), cur(b.size() + 1);
    for (size_t j = 0; j <= b.size(); ++j) prev[j] = j;
    for (size_t i = 1; i <= a.size(); ++i) {
      cur[0] = i;
      for (size_t j = 1; j <= b.size(); ++j) {
        const bool same = std::tolower(static_cast<unsigned char>(a[i - 1])) ==
                          std::tolower(static_cast<unsigned char>(b[j - 1]));
        cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (same ? 0 : 1)});
      }
      std::swap(prev, cur);
    }
    return prev[b.size()];
  };
  // The distance costs |name| x |candidate|: a hint for a name of thousands
  // of characters would take minutes and help no one.
  constexpr size_t kLongest = 64;
  std::string best;
  if (name.size() > kLongest) return best;
  size_t bestd = std::max<size_t>(2, name.size() / 3) + 1;
  for (const auto& c : candidates) {
    if (c.size() > kLongest || c.size() + bestd <= name.size() || name.size() + bestd <= c.size()) continue;
    const size_t d = distance(name, c);
    if (d < bestd) bestd = d, best = c;
  }
  return best;
}

namespace {

constexpr int kMaxDepth = 200;  // expression nesting: bounded recursion on any input

// ---------------------------------------------------------------------------
// Expression syntax tree

struct Ast {
  enum Kind { Number, Name, Neg, Binary, Call, Pair, Member } kind = Number;
  char op = 0;         // Binary: + - * / ; Member: x or y
  double number = 0.0;
  std::string name;    // Name, Call
  std::vector<std::unique_ptr<Ast>> args;
  SourceLocation at;
  Ast() = default;
  Ast(const Ast&) = delete;
  Ast& operator=(const Ast&) = delete;
  // Iterative: `1 + 1 + ... + 1` with 300,000 terms is a chain that deep,
  // and the default destructor's recursion overflowed the stack.
  ~Ast() {
    std::vector<std::unique_ptr<Ast>> owned;
    for (auto& c : args)
      if (c) owned.push_back(std::move(c));
    while (!owned.empty()) {
      std::unique_ptr<Ast> n = std::move(owned.back());
      owned.pop_back();
      for (auto& c : n->args)
        if (c) owned.push_back(std::move(c));
    }
  }
};
using AstPtr = std::unique_ptr<Ast>;

struct Statement {
  std::vector<Token> tokens;  // without the end of line
  SourceLocation at() const { return tokens.front().at; }
};

// A cursor over one statement's tokens.
class Cursor {
 public:
  Cursor(const Statement& s, const std::string& file) : t_(s.tokens), file_(file) {}
  bool done() const { return k_ >= t_.size(); }
  const Token& peek() const { return k_ < t_.size() ? t_[k_] : endToken(); }
  const Token& next() {
    const Token& tok = peek();
    if (k_ < t_.size()) ++k_;
    return tok;
  }
  [[noreturn]] void fail(const Token& at, const std::string& msg) const { throw LinkageError(file_, at.at, msg); }
  [[noreturn]] void fail(SourceLocation at, const std::string& msg) const { throw LinkageError(file_, at, msg); }
  const Token& expectName(const char* what) {
    const Token& tok = next();
    if (tok.kind != Token::Kind::Name) fail(tok, std::string("expected ") + what + describe(tok));
    return tok;
  }
  void expectPunct(const char* p) {
    const Token& tok = next();
    if (!tok.is(p)) fail(tok, std::string("expected '") + p + "'" + describe(tok));
  }
  void expectKeyword(const char* k) {
    const Token& tok = next();
    if (!tok.isName(k)) fail(tok, std::string("expected '") + k + "'" + describe(tok));
  }
  bool accept(const char* p) {
    if (peek().is(p)) return ++k_, true;
    return false;
  }
  void expectEnd() {
    if (!done()) fail(peek(), "unexpected '" + peek().text + "' at the end of the statement");
  }
  static std::string describe(const Token& t) {
    switch (t.kind) {
      case Token::Kind::EndOfLine:
      case Token::Kind::EndOfFile: return ", found the end of the line";
      case Token::Kind::Number: return ", found the number " + t.text;
      default: return ", found '" + t.text + "'";
    }
  }

  AstPtr expression() { return sum(0); }

 private:
  const Token& endToken() const {
    static thread_local Token end;
    end = {Token::Kind::EndOfLine, "", 0.0, t_.empty() ? SourceLocation{} : t_.back().at, t_.empty() ? 0 : t_.back().offset};
    if (!t_.empty()) end.at.col += static_cast<int>(t_.back().text.size());
    return end;
  }
  void depth(int d, const Token& at) const {
    if (d > kMaxDepth) fail(at, "expression nested too deeply");
  }
  // Left-associative binary levels: sum of products of unaries.
  AstPtr sum(int d) { return binaryLevel(d, "+", "-", &Cursor::product); }
  AstPtr product(int d) { return binaryLevel(d, "*", "/", &Cursor::unary); }
  AstPtr binaryLevel(int d, const char* op1, const char* op2, AstPtr (Cursor::*operand)(int)) {
    depth(d, peek());
    AstPtr left = (this->*operand)(d + 1);
    while (peek().is(op1) || peek().is(op2)) {
      const Token& op = next();
      auto n = std::make_unique<Ast>();
      n->kind = Ast::Binary;
      n->op = op.text[0];
      n->at = op.at;
      n->args.push_back(std::move(left));
      n->args.push_back((this->*operand)(d + 1));
      left = std::move(n);
    }
    return left;
  }
  AstPtr unary(int d) {
    depth(d, peek());
    if (peek().is("-")) {
      const Token& op = next();
      auto n = std::make_unique<Ast>();
      n->kind = Ast::Neg;
      n->at = op.at;
      n->args.push_back(unary(d + 1));
      return n;
    }
    if (peek().is("+")) {
      next();
      return unary(d + 1);
    }
    AstPtr p = primary(d + 1);
    while (peek().is(".")) {
      next();
      const Token& m = next();
      if (!(m.isName("x") || m.isName("y"))) fail(m, "after '.', expected x or y" + describe(m));
      auto n = std::make_unique<Ast>();
      n->kind = Ast::Member;
      n->op = m.text[0];
      n->at = m.at;
      n->args.push_back(std::move(p));
      p = std::move(n);
    }
    return p;
  }
  AstPtr primary(int d) {
    depth(d, peek());
    const Token& tok = next();
    auto n = std::make_unique<Ast>();
    n->at = tok.at;
    if (tok.kind == Token::Kind::Number) {
      n->kind = Ast::Number;
      n->number = tok.number;
      return n;
    }
    if (tok.kind == Token::Kind::Name) {
      n->name = tok.text;
      if (!peek().is("(")) {
        n->kind = Ast::Name;
        return n;
      }
      next();
      n->kind = Ast::Call;
      if (!peek().is(")")) {
        do {
          n->args.push_back(sum(d + 1));
        } while (accept(","));
      }
      expectPunct(")");
      return n;
    }
    if (tok.is("(")) {
      AstPtr first = sum(d + 1);
      if (accept(",")) {
        n->kind = Ast::Pair;
        n->args.push_back(std::move(first));
        n->args.push_back(sum(d + 1));
        expectPunct(")");
        return n;
      }
      expectPunct(")");
      return first;
    }
    fail(tok, "expected a number, a name or '('" + describe(tok));
  }

  const std::vector<Token>& t_;
  const std::string& file_;
  size_t k_ = 0;
};

// ---------------------------------------------------------------------------
// Evaluation of expressions into model expressions

struct Value {
  bool vector = false;
  Expr s;
  PointExpr v{0.0, 0.0};
};

class Reader {
 public:
  Reader(std::string_view text, std::string file) : file_(std::move(file)) {
    std::vector<Token> tokens = tokenize(text, file_);
    Statement cur;
    for (auto& t : tokens) {
      if (t.kind == Token::Kind::EndOfLine || t.kind == Token::Kind::EndOfFile) {
        if (!cur.tokens.empty()) statements_.push_back(std::move(cur));
        cur = Statement();
      } else {
        cur.tokens.push_back(std::move(t));
      }
    }
  }

  Model read();

 private:
  [[noreturn]] void fail(SourceLocation at, const std::string& msg) const { throw LinkageError(file_, at, msg); }

  std::string hint(const std::string& name, const std::vector<std::string>& known) const {
    const std::string n = nearestName(name, known);
    return n.empty() ? "" : "; did you mean '" + n + "'?";
  }

  struct Scope {
    bool time = false;    // t allowed (drive laws)
    bool params = true;   // parameters allowed
    bool points = true;   // points allowed
  };

  Value eval(const Ast& a, const Scope& sc, int depth = 0);
  // Angles in the file's unit to radians and back (no factor in radians, so
  // that writing and reading a model is a fixed point).
  Expr toRadians(const Expr& e) const { return angle_scale_ == 1.0 ? e : e * Expr(angle_scale_); }
  Expr fromRadians(const Expr& e) const { return angle_scale_ == 1.0 ? e : e / Expr(angle_scale_); }
  Expr scalar(const Ast& a, const Scope& sc, const char* what) {
    Value v = eval(a, sc);
    if (v.vector) fail(a.at, std::string("expected a number for ") + what + ", found a point");
    return v.s;
  }
  PointExpr vector(const Ast& a, const Scope& sc, const char* what) {
    Value v = eval(a, sc);
    if (!v.vector) fail(a.at, std::string("expected a point (x, y) for ") + what + ", found a number");
    return v.v;
  }
  double constant(const Ast& a, const char* what) {
    const Expr e = scalar(a, Scope{false, false, false}, what);
    const double x = e.eval<double>(std::span<const double>());
    if (!std::isfinite(x)) fail(a.at, std::string(what) + " is not a finite number");
    return x;
  }
  double constantExpression(Cursor& c, const char* what) {
    const AstPtr a = c.expression();
    return constant(*a, what);
  }
  /// A physical value: an expression of the parameters (no points, no t).
  Expr physical(Cursor& c, const char* what) {
    const AstPtr a = c.expression();
    return scalar(*a, Scope{false, true, false}, what);
  }

  PointIndex resolvePoint(const std::string& name, SourceLocation usedAt);
  /// Fails at t unless it names a point (with the nearest name as a hint).
  void requirePoint(Cursor& c, const Token& t) const {
    if (points_.count(t.text)) return;
    std::vector<std::string> known;
    for (const auto& [n, p] : points_) known.push_back(n);
    c.fail(t, "unknown point '" + t.text + "'" + hint(t.text, known));
  }
  /// The element t names in `by_name` (joints by their point), or a failure at t.
  template <class Map>
  typename Map::mapped_type named(Cursor& c, const Token& t, const Map& by_name, const char* kind) const {
    if (auto it = by_name.find(t.text); it != by_name.end()) return it->second;
    std::vector<std::string> known;
    for (const auto& [n, j] : by_name) known.push_back(n);
    c.fail(t, std::string("unknown ") + kind + " '" + t.text + "'" + hint(t.text, known));
  }
  /// Every point, each after the points it uses: an iterative depth-first
  /// order, so that a chain of 100,000 points defined by later ones needs no
  /// deeper stack than one point does.
  void resolvePointsInOrder();
  BodyIndex body(const Token& t) const;
  void claim(const std::string& kind, const Token& name);
  void declareNames();

  // statements by keyword
  void units(Cursor& c);
  void param(Cursor& c);
  void body(Cursor& c);
  void revolute(Cursor& c);
  void prismatic(Cursor& c);
  void drive(Cursor& c);
  void spring(Cursor& c);
  void torque(Cursor& c);
  void gravity(Cursor& c);
  void force(Cursor& c);
  void initial(Cursor& c);
  void simulate(Cursor& c);
  void output(Cursor& c);

  std::string file_;
  std::vector<Statement> statements_;
  ModelBuilder b_ = [] {
    ModelBuilder b;
    b.setAngleUnit("deg");  // the file's default
    return b;
  }();
  double angle_scale_ = M_PI / 180.0;  // degrees unless `units angle rad`
  std::map<std::string, SourceLocation> defined_;  // "kind:name" -> where
  std::map<std::string, Expr> params_;
  struct PendingPoint {
    const Statement* stmt;
    AstPtr ast;
    int state = 0;  // 0 not yet, 1 being resolved, 2 done
    PointIndex index;
  };
  std::map<std::string, PendingPoint> points_;
  std::set<std::string> rates_set_;  // what has an initial rate ("crank", "revolute A")
  std::vector<std::string> point_order_;
  std::map<std::string, BodyIndex> bodies_;
  std::map<std::string, JointIndex> joints_;
  std::map<std::string, PrismaticIndex> prismatics_;
  std::vector<std::string> body_names_;
  bool span_set_ = false;
};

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
    case Ast::Name: {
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
      Value l = sub(0), r = sub(1);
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
    case Ast::Call: {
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
      for (size_t k = 0; k < a.args.size(); ++k) v.push_back(sub(k));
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
  }
  fail(a.at, "bad expression");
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

void Reader::revolute(Cursor& c) {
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

// prismatic P GUIDE SLIDER angle EXPR | toward Q: SLIDER slides on GUIDE
// through P along the angle (the file's unit, at t = 0) or toward point Q.
void Reader::prismatic(Cursor& c) {
  const Token& at = c.expectName("the joint's point");
  requirePoint(c, at);
  const Token& bi = c.expectName("the guide body");
  const Token& bj = c.expectName("the sliding body");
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
  if (i == j) c.fail(bj, "a prismatic joint joins two different bodies");
  if (j.value != 0) {
    const auto& pts = b_.bodyPoints(j);
    if (std::find(pts.begin(), pts.end(), p) == pts.end())
      c.fail(bj, "the sliding body '" + bj.text + "' does not carry point '" + at.text + "' (list it on the body's line)");
  }
  std::string name = at.text;
  for (int k = 2; prismatics_.count(name); ++k) name = at.text + "_" + std::to_string(k);
  prismatics_[name] = b_.addPrismatic(name, p, i, j, angle, toward);
  defined_["prismatic:" + name] = at.at;
}

void Reader::drive(Cursor& c) {
  const Token& first = c.expectName("a body, 'revolute' or 'prismatic'");
  std::string name = first.text;
  bool joint = false;
  const Token* target = &first;
  if (first.isName("prismatic")) {
    target = &c.expectName("the driven joint's point");
    name = target->text;
    c.expectKeyword("distance");
    c.expectPunct("=");
    const AstPtr law = c.expression();
    c.expectEnd();
    MotionLaw m = MotionLaw::expression(scalar(*law, Scope{true, false, false}, "the drive law"));
    if (!std::isfinite(m.derivative(0, 0.0)) || !std::isfinite(m.derivative(2, 0.0)))
      fail(law->at, "the drive law is not finite at t = 0");
    b_.addSlideDriver(name, named(c, *target, prismatics_, "prismatic joint"), m);
    defined_["driver:" + name] = target->at;
    return;
  }
  if (first.isName("revolute")) {
    joint = true;
    target = &c.expectName("the driven joint's point");
    name = target->text;
  }
  c.expectKeyword("angle");
  c.expectPunct("=");
  const AstPtr law = c.expression();
  c.expectEnd();
  const Expr f = toRadians(scalar(*law, Scope{true, false, false}, "the drive law"));
  MotionLaw m = MotionLaw::expression(f);
  // Reject laws that are not finite at t = 0 (division by t, sqrt of negative...).
  if (!std::isfinite(m.derivative(0, 0.0)) || !std::isfinite(m.derivative(2, 0.0)))
    fail(law->at, "the drive law is not finite at t = 0");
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
  const Token& first = c.expectName("a body, 'revolute' or 'prismatic'");
  InitialRate r;
  const Token* target = &first;
  std::string subject;
  if (first.isName("revolute") || first.isName("prismatic")) {
    target = &c.expectName("the joint's point");
    if (first.isName("revolute")) {
      r.kind = Driver::Kind::JointAngle;
      r.joint = named(c, *target, joints_, "revolute");
    } else {
      r.kind = Driver::Kind::Slide;
      r.prismatic = named(c, *target, prismatics_, "prismatic joint");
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

Model Reader::read() {
  static const std::vector<std::string> keywords = {"units",  "param",    "point",  "body",    "revolute",
                                                    "prismatic", "drive", "spring", "torque", "gravity",
                                                    "force", "initial", "simulate", "output"};
  // Pass 1: keywords, names and their places, so that any order works.
  std::vector<std::pair<const Statement*, std::string>> byKind;
  for (const auto& s : statements_) {
    const Token& k = s.tokens.front();
    if (k.kind != Token::Kind::Name || std::find(keywords.begin(), keywords.end(), k.text) == keywords.end())
      fail(k.at, "unknown statement '" + k.text + "'" + hint(k.text, keywords));
    byKind.emplace_back(&s, k.text);
    if (k.text == "point" || k.text == "param" || k.text == "body") {
      if (s.tokens.size() < 2 || s.tokens[1].kind != Token::Kind::Name)
        fail(s.tokens.size() < 2 ? k.at : s.tokens[1].at, "expected a name after '" + k.text + "'");
      const Token& name = s.tokens[1];
      if (name.text == "ground" || name.text == "t" || name.text == "pi")
        fail(name.at, "'" + name.text + "' is a reserved name");
      claim(k.text == "param" ? "parameter" : k.text, name);
      if (k.text == "body") body_names_.push_back(name.text);
    }
  }
  auto each = [&](const char* kind, auto&& fn) {
    for (const auto& [s, k] : byKind)
      if (k == kind) {
        Cursor c(*s, file_);
        c.next();  // the keyword
        try {
          fn(c);
        } catch (const ModelError& e) {
          fail(s->at(), e.what());
        }
      }
  };
  each("units", [&](Cursor& c) { units(c); });
  each("param", [&](Cursor& c) { param(c); });
  // Points: parse all, then resolve in file order (dependencies on demand).
  for (const auto& [s, k] : byKind)
    if (k == "point") {
      Cursor c(*s, file_);
      c.next();
      const Token& name = c.expectName("a point name");
      c.expectPunct("=");
      AstPtr ast = c.expression();
      c.expectEnd();
      points_[name.text] = PendingPoint{s, std::move(ast), 0, PointIndex()};
      point_order_.push_back(name.text);
    }
  resolvePointsInOrder();
  each("body", [&](Cursor& c) { body(c); });
  each("revolute", [&](Cursor& c) { revolute(c); });
  each("prismatic", [&](Cursor& c) { prismatic(c); });
  each("drive", [&](Cursor& c) { drive(c); });
  each("spring", [&](Cursor& c) { spring(c); });
  each("torque", [&](Cursor& c) { torque(c); });
  each("gravity", [&](Cursor& c) { gravity(c); });
  each("force", [&](Cursor& c) { force(c); });
  each("initial", [&](Cursor& c) { initial(c); });
  each("simulate", [&](Cursor& c) { simulate(c); });
  each("output", [&](Cursor& c) { output(c); });
  if (bodies_.empty()) fail({1, 1}, "the file defines no body");
  try {
    return b_.build();
  } catch (const ModelError& e) {
    SourceLocation at{1, 1};
    if (auto it = defined_.find(e.subject); it != defined_.end()) at = it->second;
    fail(at, e.what());
  }
}

}  // namespace

Model parseLinkage(std::string_view text, const std::string& file) { return Reader(text, file).read(); }

Model loadLinkage(const std::string& path) {
  return parseLinkage(common::readFileBounded(path, common::kLinkageFileBudget, "linkage file"), path);
}

}  // namespace mechsynth::multibody
