#include "mechsynth/multibody/model/model.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include "mechsynth/multibody/model/jet.hpp"

namespace mechsynth::multibody {

double MotionLaw::derivative(int k, double t) const {
  switch (kind) {
    case Kind::ConstantSpeed: return k == 0 ? c[0] * t : (k == 1 ? c[0] : 0.0);
    case Kind::Polynomial: {
      double sum = 0.0;
      for (size_t n = static_cast<size_t>(k); n < c.size(); ++n) {
        double coef = c[n];
        for (int m = 0; m < k; ++m) coef *= static_cast<double>(n - static_cast<size_t>(m));
        sum += coef * std::pow(t, static_cast<double>(n - static_cast<size_t>(k)));
      }
      return sum;
    }
    case Kind::Harmonic: {
      const double a = c[0], w = c[1], ph = c[2];
      if (k == 0) return a * std::sin(w * t + ph);
      if (k == 1) return a * w * std::cos(w * t + ph);
      return -a * w * w * std::sin(w * t + ph);
    }
    case Kind::Expression: {
      const Jet2 tt(t, 1.0, 0.0);
      thread_local std::vector<Jet2> work;
      Jet2 v;
      tape->eval<Jet2>(std::span<const Jet2>(&tt, 1), work, &v);
      return k == 0 ? v.v : (k == 1 ? v.d : v.dd);
    }
  }
  return 0.0;
}

std::vector<double> Model::nominal() const {
  std::vector<double> p;
  for (const auto& q : parameters_) p.push_back(q.nominal);
  return p;
}

std::vector<std::string> Model::parameterNames() const {
  std::vector<std::string> n;
  for (const auto& q : parameters_) n.push_back(q.name);
  return n;
}

namespace {
template <class V>
std::optional<int> findByName(const V& v, const std::string& name) {
  for (size_t k = 0; k < v.size(); ++k)
    if (v[k].name == name) return static_cast<int>(k);
  return std::nullopt;
}
}  // namespace

std::optional<ParamIndex> Model::findParameter(const std::string& name) const {
  if (auto k = findByName(parameters_, name)) return ParamIndex(*k);
  return std::nullopt;
}
std::optional<PointIndex> Model::findPoint(const std::string& name) const {
  if (auto k = findByName(points_, name)) return PointIndex(*k);
  return std::nullopt;
}
std::optional<int> Model::outputColumn(const std::string& point) const {
  const auto p = findPoint(point);
  if (!p) return std::nullopt;
  const auto it = std::find(outputs_.begin(), outputs_.end(), *p);
  if (it == outputs_.end()) return std::nullopt;
  return 2 * static_cast<int>(it - outputs_.begin());
}
std::optional<BodyIndex> Model::findBody(const std::string& name) const {
  if (auto k = findByName(bodies_, name)) return BodyIndex(*k);
  return std::nullopt;
}

int Model::attachment(BodyIndex b, PointIndex p) const {
  const auto it = attachment_of_.find(static_cast<std::uint64_t>(b.u()) << 32 | p.u());
  return it == attachment_of_.end() ? -1 : it->second;
}

void Model::compileGeometry() {
  std::vector<Expr> roots;
  for (const auto& p : points_) roots.insert(roots.end(), {p.p0.x, p.p0.y});
  for (size_t b = 1; b < bodies_.size(); ++b) roots.insert(roots.end(), {frame_origin_[b].x, frame_origin_[b].y});
  for (const auto& s : springs_)
    if (s.free_length) roots.push_back(*s.free_length);
  for (const auto& j : prismatics())
    if (j.angle) roots.push_back(*j.angle);
  // The physical values, in physicalLayout()'s order.
  const size_t first = roots.size();
  for (size_t b = 1; b < bodies_.size(); ++b) {
    const auto& mp = bodies_[b].mass;
    roots.insert(roots.end(), {mp ? mp->mass : Expr(0.0), mp ? mp->inertia : Expr(0.0)});
  }
  auto here = [&] { return static_cast<int>(roots.size() - first); };
  PhysicalLayout& l = physical_layout_;
  l.springs = here();
  for (const auto& s : springs_) roots.insert(roots.end(), {s.stiffness, s.damping});
  l.torques = here();
  for (const auto& t : torques_) roots.push_back(t.value);
  l.gravity = here();
  roots.insert(roots.end(), {gravity_.x, gravity_.y});
  l.forces = here();
  for (const auto& f : forces_) roots.insert(roots.end(), {f.value.x, f.value.y});
  l.rates = here();
  for (const auto& r : rates_) roots.push_back(r.value);
  l.size = here();
  geometry_tape_ = ExprTape(roots);
}

namespace {
// f(joint) with the joint of kind `kind` (its place in JointKinds) at `index`.
template <class F>
void withJoint(const JointKinds::Vectors& joints, int kind, int index, F&& f) {
  JointKinds::forEach([&](auto k) {
    using K = typename decltype(k)::type;
    if (JointKinds::position<K>() == kind) f(std::get<std::vector<K>>(joints)[static_cast<size_t>(index)]);
  });
}
}  // namespace

std::string Model::constraintName(int row) const {
  const RowOwner& o = rowOwner(row);
  if (o.kind == RowOwner::kDriver) return "driver '" + drivers_[static_cast<size_t>(o.index)].name + "'";
  std::string name;
  withJoint(joints_, o.kind, o.index, [&](const auto& j) {
    name = std::string(j.kind()) + " '" + j.name + "' (" + j.rowName(o.component) + ")";
  });
  return name;
}

std::string Model::constraintSubject(int row) const {
  const RowOwner& o = rowOwner(row);
  if (o.kind == RowOwner::kDriver) return "driver:" + drivers_[static_cast<size_t>(o.index)].name;
  std::string subject;
  withJoint(joints_, o.kind, o.index, [&](const auto& j) { subject = std::string(j.kSubject) + ":" + j.name; });
  return subject;
}

}  // namespace mechsynth::multibody
