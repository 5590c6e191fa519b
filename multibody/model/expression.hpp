// Scalar expressions of the model's named parameters.
//
// Point coordinates, driver laws' offsets and spring free lengths are written
// as expressions of the parameters (`(xA + xB) / 2`), so that every quantity
// the model derives from them can be evaluated in double or in forward-mode
// dual numbers, which gives their exact derivatives with respect to p.
#pragma once

#include <memory>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <unsupported/Eigen/AutoDiff>

namespace mechsynth::multibody {

/// Forward-mode dual number: value and gradient with respect to the parameters.
using Dual = Eigen::AutoDiffScalar<Eigen::VectorXd>;
/// The same for up to kInlineDuals parameters, its gradient held inline: no
/// allocation per operation (with Dual, a sensitivity run's geometry spends
/// most of its time in malloc and free).
inline constexpr int kInlineDuals = 8;
using InlineDual = Eigen::AutoDiffScalar<Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kInlineDuals, 1>>;

enum class Op { Constant, Parameter, Neg, Add, Sub, Mul, Div, Sin, Cos, Tan, Sqrt, Atan2, Hypot };

class Expr {
 public:
  Expr(double value = 0.0);  // NOLINT: a number is an expression
  static Expr parameter(int index);

  /// Value of the expression for the parameter vector p (double, Dual or Jet2);
  /// shared subexpressions are evaluated once (see ExprTape).
  template <class S>
  S eval(std::span<const S> p) const;

  /// True when the expression does not depend on any parameter.
  bool isConstant() const;
  /// The expression as text, with parameter names taken from `names`;
  /// subexpressions found in `named` (by identity) are written as their name.
  std::string toString(const std::vector<std::string>& names,
                       const std::vector<std::pair<Expr, std::string>>& named = {}) const;
  /// Identity of the shared node (equal for copies of one expression).
  const void* id() const { return node_.get(); }

  friend Expr operator-(const Expr& a);
  friend Expr operator+(const Expr& a, const Expr& b);
  friend Expr operator-(const Expr& a, const Expr& b);
  friend Expr operator*(const Expr& a, const Expr& b);
  friend Expr operator/(const Expr& a, const Expr& b);
  friend Expr sin(const Expr& a);
  friend Expr cos(const Expr& a);
  friend Expr tan(const Expr& a);
  friend Expr sqrt(const Expr& a);
  friend Expr atan2(const Expr& y, const Expr& x);
  friend Expr hypot(const Expr& a, const Expr& b);

  struct Node;  ///< opaque: defined in expression.cpp

 private:
  Expr(std::shared_ptr<const Node> node) : node_(std::move(node)) {}
  static Expr make(Op op, const Expr& a, const Expr* b = nullptr);  // b: binary operations only
  std::shared_ptr<const Node> node_;
};

/// Expressions compiled into one linear program: shared subexpressions (a
/// point used by other points) appear once, so evaluation is linear in the
/// number of distinct nodes, iterative (no recursion), and fast enough to run
/// once per simulation.
class ExprTape {
 public:
  ExprTape() = default;
  explicit ExprTape(const std::vector<Expr>& roots);
  /// out[k] = roots[k](p); `work` is scratch of any size.
  template <class S>
  void eval(std::span<const S> p, std::vector<S>& work, S* out) const;
  size_t size() const { return code_.size(); }
  /// How many values eval writes to out.
  size_t outputs() const { return roots_.size(); }
  bool usesParameters() const;

 private:
  struct Instr {
    Op op;
    int a = -1, b = -1;  // operand slots
    double value = 0.0;  // Constant
    int index = -1;      // Parameter
  };
  std::vector<Instr> code_;
  std::vector<int> roots_;
};

/// A planar point whose coordinates are expressions [model length unit].
struct PointExpr {
  Expr x, y;
};
inline PointExpr operator+(const PointExpr& a, const PointExpr& b) { return {a.x + b.x, a.y + b.y}; }
inline PointExpr operator-(const PointExpr& a, const PointExpr& b) { return {a.x - b.x, a.y - b.y}; }
inline PointExpr operator*(const Expr& s, const PointExpr& a) { return {s * a.x, s * a.y}; }
inline PointExpr operator/(const PointExpr& a, const Expr& s) { return {a.x / s, a.y / s}; }

}  // namespace mechsynth::multibody
