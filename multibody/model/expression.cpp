#include "mechsynth/multibody/model/expression.hpp"

#include "mechsynth/multibody/model/dual_math.hpp"
#include "mechsynth/multibody/model/jet.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <unordered_map>
#include <vector>

namespace mechsynth::multibody {

struct Expr::Node {
  Op op;
  double value = 0.0;  // Constant
  int index = -1;      // Parameter
  mutable std::shared_ptr<const Node> a, b;  // mutable: the destructor takes them apart
  Node(Op o, double v, int i, std::shared_ptr<const Node> x, std::shared_ptr<const Node> y)
      : op(o), value(v), index(i), a(std::move(x)), b(std::move(y)) {}
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;
  // Iterative: a sum of 300,000 terms is a chain that deep, and the default
  // destructor's recursion through shared_ptr overflowed the stack. Children
  // this node alone owns are taken apart here, one level at a time.
  ~Node() {
    std::vector<std::shared_ptr<const Node>> owned;
    auto take = [&](std::shared_ptr<const Node>& p) {
      if (p && p.use_count() == 1) owned.push_back(std::move(p));
      p.reset();
    };
    take(a), take(b);
    while (!owned.empty()) {
      std::shared_ptr<const Node> n = std::move(owned.back());
      owned.pop_back();
      take(n->a), take(n->b);
    }  // n dies here with no children left
  }
};

Expr::Expr(double value) : node_(std::make_shared<const Node>(Op::Constant, value, -1, nullptr, nullptr)) {}

Expr Expr::parameter(int index) {
  return Expr(std::make_shared<const Node>(Op::Parameter, 0.0, index, nullptr, nullptr));
}

Expr Expr::make(Op op, const Expr& a, const Expr* b) {
  return Expr(std::make_shared<const Node>(op, 0.0, -1, a.node_, b ? b->node_ : nullptr));
}

Expr operator-(const Expr& a) { return Expr::make(Op::Neg, a); }
Expr operator+(const Expr& a, const Expr& b) { return Expr::make(Op::Add, a, &b); }
Expr operator-(const Expr& a, const Expr& b) { return Expr::make(Op::Sub, a, &b); }
Expr operator*(const Expr& a, const Expr& b) { return Expr::make(Op::Mul, a, &b); }
Expr operator/(const Expr& a, const Expr& b) { return Expr::make(Op::Div, a, &b); }
Expr sin(const Expr& a) { return Expr::make(Op::Sin, a); }
Expr cos(const Expr& a) { return Expr::make(Op::Cos, a); }
Expr tan(const Expr& a) { return Expr::make(Op::Tan, a); }
Expr sqrt(const Expr& a) { return Expr::make(Op::Sqrt, a); }
Expr atan2(const Expr& y, const Expr& x) { return Expr::make(Op::Atan2, y, &x); }
Expr hypot(const Expr& a, const Expr& b) { return Expr::make(Op::Hypot, a, &b); }

namespace {

using Named = std::vector<std::pair<Expr, std::string>>;
using NamedMap = std::unordered_map<const void*, std::string>;

void print(std::ostream& os, const Expr::Node* n, const std::vector<std::string>& names, const NamedMap& named,
           bool root) {
  if (!root)
    if (auto it = named.find(n); it != named.end()) {
      os << it->second;
      return;
    }
  auto sub = [&](const Expr::Node* c) { print(os, c, names, named, false); };
  auto bin = [&](const char* s) {
    os << '(';
    sub(n->a.get());
    os << ' ' << s << ' ';
    sub(n->b.get());
    os << ')';
  };
  auto fn = [&](const char* s) {
    os << s << '(';
    sub(n->a.get());
    if (n->b) {
      os << ", ";
      sub(n->b.get());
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
      if (n->index < static_cast<int>(names.size())) os << names[static_cast<size_t>(n->index)];
      else os << 'p' << n->index;
      break;
    case Op::Neg: os << "-"; sub(n->a.get()); break;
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

ExprTape::ExprTape(const std::vector<Expr>& roots) {
  // Iterative post-order over the DAG; each distinct node gets one slot.
  std::unordered_map<const Expr::Node*, int> slot;
  std::vector<std::pair<const Expr::Node*, bool>> stack;
  for (const auto& r : roots) {
    stack.emplace_back(static_cast<const Expr::Node*>(r.id()), false);
    while (!stack.empty()) {
      auto [n, expanded] = stack.back();
      stack.pop_back();
      if (slot.count(n)) continue;
      if (!expanded) {
        stack.emplace_back(n, true);
        if (n->b && !slot.count(n->b.get())) stack.emplace_back(n->b.get(), false);
        if (n->a && !slot.count(n->a.get())) stack.emplace_back(n->a.get(), false);
        continue;
      }
      Instr in;
      in.op = n->op;
      in.value = n->value;
      in.index = n->index;
      if (n->a) in.a = slot.at(n->a.get());
      if (n->b) in.b = slot.at(n->b.get());
      slot[n] = static_cast<int>(code_.size());
      code_.push_back(in);
    }
    roots_.push_back(slot.at(static_cast<const Expr::Node*>(r.id())));
  }
}

bool ExprTape::usesParameters() const {
  return std::any_of(code_.begin(), code_.end(), [](const Instr& i) { return i.op == Op::Parameter; });
}

template <class S>
void ExprTape::eval(std::span<const S> p, std::vector<S>& w, S* out) const {
  using std::sin, std::cos, std::tan, std::sqrt;
  w.resize(code_.size());
  for (size_t k = 0; k < code_.size(); ++k) {
    const Instr& in = code_[k];
    const S* A = in.a >= 0 ? &w[static_cast<size_t>(in.a)] : nullptr;
    const S* B = in.b >= 0 ? &w[static_cast<size_t>(in.b)] : nullptr;
    switch (in.op) {
      case Op::Constant: w[k] = constantLike<S>(in.value, p); break;
      case Op::Parameter:
        w[k] = static_cast<size_t>(in.index) < p.size() ? p[static_cast<size_t>(in.index)]
                                                        : constantLike<S>(std::nan(""), p);
        break;
      case Op::Neg: w[k] = S(-*A); break;
      case Op::Add: w[k] = S(*A + *B); break;
      case Op::Sub: w[k] = S(*A - *B); break;
      case Op::Mul: w[k] = S(*A * *B); break;
      case Op::Div: w[k] = S(*A / *B); break;
      case Op::Sin: w[k] = S(sin(*A)); break;
      case Op::Cos: w[k] = S(cos(*A)); break;
      case Op::Tan: w[k] = S(tan(*A)); break;
      case Op::Sqrt: w[k] = S(sqrt(*A)); break;
      case Op::Atan2: w[k] = atan2Of(*A, *B); break;
      case Op::Hypot: w[k] = hypotOf(*A, *B); break;
    }
  }
  for (size_t r = 0; r < roots_.size(); ++r) out[r] = w[static_cast<size_t>(roots_[r])];
}
template void ExprTape::eval<double>(std::span<const double>, std::vector<double>&, double*) const;
template void ExprTape::eval<Dual>(std::span<const Dual>, std::vector<Dual>&, Dual*) const;
template void ExprTape::eval<InlineDual>(std::span<const InlineDual>, std::vector<InlineDual>&, InlineDual*) const;
template void ExprTape::eval<Jet2>(std::span<const Jet2>, std::vector<Jet2>&, Jet2*) const;

template <class S>
S Expr::eval(std::span<const S> p) const {
  const ExprTape tape({*this});
  std::vector<S> work;
  S out;
  tape.eval<S>(p, work, &out);
  return out;
}
template double Expr::eval<double>(std::span<const double>) const;
template Dual Expr::eval<Dual>(std::span<const Dual>) const;
template Jet2 Expr::eval<Jet2>(std::span<const Jet2>) const;

bool Expr::isConstant() const { return !ExprTape({*this}).usesParameters(); }

std::string Expr::toString(const std::vector<std::string>& names, const Named& named) const {
  NamedMap map;
  for (const auto& [e, label] : named) map.emplace(e.id(), label);  // the first name of a node wins
  std::ostringstream os;
  print(os, node_.get(), names, map, true);
  return os.str();
}

}  // namespace mechsynth::multibody
