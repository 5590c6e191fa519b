// The linkage file's reader: its statements by keyword, its expressions
// into the model's, its points resolved on demand (linkage_parser.cpp says
// the order); linkage_expressions.cpp and linkage_statements.cpp define it.
#pragma once

#include <cmath>
#include <map>
#include <set>
#include <span>
#include <string>
#include <vector>

#include "mechsynth/multibody/builder/model_builder.hpp"
#include "mechsynth/multibody/format/linkage_syntax.hpp"

namespace mechsynth::multibody::linkage_detail {

struct Value {
  bool vector = false;
  Expr s;
  PointExpr v{0.0, 0.0};
};

/// The names an expression is written with: the parameters', and points'
/// coordinates ("P.x") where they share an expression.
struct ExprNames {
  const std::vector<std::string>& parameters;
  const std::vector<std::pair<Expr, std::string>>& points;
};

/// Every joint's statement, kind by kind, one per line (written beside the
/// readers in linkage_statements.cpp).
std::string jointStatements(const Model& m, const ExprNames& names);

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

  /// A statement's keyword and its reader, in the order they are read.
  struct StatementKind {
    const char* keyword;
    void (Reader::*read)(Cursor&);
  };
  /// Every statement but `point` (parsed first, resolved on demand).
  static const std::vector<StatementKind>& statements();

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
  Value evalName(const Ast& a, const Scope& sc);
  Value evalBinary(const Ast& a, const Value& l, const Value& r) const;
  Value evalCall(const Ast& a, const Scope& sc, int depth);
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
  /// Every `point` statement parsed, then resolved (resolvePointsInOrder).
  void readPoints(const std::vector<std::pair<const Statement*, std::string>>& byKind);
  BodyIndex body(const Token& t) const;
  void claim(const std::string& kind, const Token& name);
  void declareNames();

  // statements by keyword (linkage_statements.cpp lists them)
  void units(Cursor& c);
  void param(Cursor& c);
  void body(Cursor& c);
  /// A joint of kind K (JointKinds) by its keyword.
  template <class K>
  void joint(Cursor& c);
  void prismatic(Cursor& c);
  void slot(Cursor& c);
  void slide(Cursor& c, bool turns);  // a prismatic joint, or a pin in a slot
  void drive(Cursor& c);
  MotionLaw driveLaw(Cursor& c, const char* keyword, bool angle);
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

}  // namespace mechsynth::multibody::linkage_detail
