#include "multibody/expression.hpp"

#include "multibody/jet.hpp"

#include <cmath>
#include <sstream>

namespace mechsynth::multibody {

struct Expr::Node {
  Op op;
  double value = 0.0;  // Constant
  int index = -1;      // Parameter
  std::shared_ptr<const Node> a, b;
};

Expr::Expr(double value) : node_(std::make_shared<Node>(Node{Op::Constant, value, -1, {}, {}})) {}

Expr Expr::parameter(int index) {
  return Expr(std::make_shared<const Node>(Node{Op::Parameter, 0.0, index, {}, {}}));
}

Expr Expr::make(Op op, const Expr& a, const Expr& b) {
  return Expr(std::make_shared<const Node>(Node{op, 0.0, -1, a.node_, b.node_}));
}

Expr operator-(const Expr& a) { return Expr::make(Op::Neg, a); }
Expr operator+(const Expr& a, const Expr& b) { return Expr::make(Op::Add, a, b); }
Expr operator-(const Expr& a, const Expr& b) { return Expr::make(Op::Sub, a, b); }
Expr operator*(const Expr& a, const Expr& b) { return Expr::make(Op::Mul, a, b); }
Expr operator/(const Expr& a, const Expr& b) { return Expr::make(Op::Div, a, b); }
Expr sin(const Expr& a) { return Expr::make(Op::Sin, a); }
Expr cos(const Expr& a) { return Expr::make(Op::Cos, a); }
Expr tan(const Expr& a) { return Expr::make(Op::Tan, a); }
Expr sqrt(const Expr& a) { return Expr::make(Op::Sqrt, a); }
Expr atan2(const Expr& y, const Expr& x) { return Expr::make(Op::Atan2, y, x); }
Expr hypot(const Expr& a, const Expr& b) { return Expr::make(Op::Hypot, a, b); }

namespace {

template <class S>
S evalNode(const void* raw, std::span<const S> p) {
  const auto& n = *static_cast<const Expr::Node*>(raw);
  using std::sin, std::cos, std::tan, std::sqrt, std::atan2;
  auto A = [&] { return evalNode<S>(n.a.get(), p); };
  auto B = [&] { return evalNode<S>(n.b.get(), p); };
  switch (n.op) {
    case Op::Constant: return S(n.value);
    case Op::Parameter: return p[static_cast<size_t>(n.index)];
    case Op::Neg: return S(-A());
    case Op::Add: return S(A() + B());
    case Op::Sub: return S(A() - B());
    case Op::Mul: return S(A() * B());
    case Op::Div: return S(A() / B());
    case Op::Sin: return S(sin(A()));
    case Op::Cos: return S(cos(A()));
    case Op::Tan: return S(tan(A()));
    case Op::Sqrt: return S(sqrt(A()));
    case Op::Atan2: return S(atan2(A(), B()));
    case Op::Hypot: {
      const S a = A(), b = B();
      return S(sqrt(a * a + b * b));
    }
  }
  return S(0.0);
}

bool constantNode(const Expr::Node* n) {
  if (!n) return true;
  if (n->op == Op::Parameter) return false;
  return constantNode(n->a.get()) && constantNode(n->b.get());
}

void print(std::ostream& os, const Expr::Node* n, const std::vector<std::string>& names) {
  auto bin = [&](const char* s) {
    os << '(';
    print(os, n->a.get(), names);
    os << ' ' << s << ' ';
    print(os, n->b.get(), names);
    os << ')';
  };
  auto fn = [&](const char* s) {
    os << s << '(';
    print(os, n->a.get(), names);
    if (n->b) {
      os << ", ";
      print(os, n->b.get(), names);
    }
    os << ')';
  };
  switch (n->op) {
    case Op::Constant: {
      std::ostringstream v;
      v.precision(17);
      v << n->value;
      os << v.str();
      break;
    }
    case Op::Parameter:
      os << (n->index < static_cast<int>(names.size()) ? names[static_cast<size_t>(n->index)]
                                                        : "p" + std::to_string(n->index));
      break;
    case Op::Neg: os << "-"; print(os, n->a.get(), names); break;
    case Op::Add: bin("+"); break;
    case Op::Sub: bin("-"); break;
    case Op::Mul: bin("*"); break;
    case Op::Div: bin("/"); break;
    case Op::Sin: fn("sin"); break;
    case Op::Cos: fn("cos"); break;
    case Op::Tan: fn("tan"); break;
    case Op::Sqrt: fn("sqrt"); break;
    case Op::Atan2: fn("atan2"); break;
    case Op::Hypot: fn("hypot"); break;
  }
}

}  // namespace

template <class S>
S Expr::eval(std::span<const S> p) const {
  return evalNode<S>(node_.get(), p);
}
template double Expr::eval<double>(std::span<const double>) const;
template Dual Expr::eval<Dual>(std::span<const Dual>) const;
template Jet2 Expr::eval<Jet2>(std::span<const Jet2>) const;

bool Expr::isConstant() const { return constantNode(node_.get()); }

std::string Expr::toString(const std::vector<std::string>& names) const {
  std::ostringstream os;
  print(os, node_.get(), names);
  return os.str();
}

}  // namespace mechsynth::multibody
