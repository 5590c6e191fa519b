#include "mechsynth/synth/synthesis/path_defects.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "mechsynth/multibody/model/geometry.hpp"

namespace mechsynth::synth {

namespace {

using multibody::BodyIndex;
using multibody::Dual;

/// The shortest, the longest and the other two lengths.
std::array<double, 4> sorted(const FourBarLinks& l) {
  std::array<double, 4> v{l.ground, l.crank, l.coupler, l.rocker};
  std::sort(v.begin(), v.end());
  return v;
}

// The four joints at t0 (O1, O2, A, B) with their derivatives in the `sens` parameters.
std::array<multibody::Vec2<Dual>, 4> jointsAt(const multibody::Model& m, const FourBarShape& s,
                                               std::span<const double> p, const std::vector<int>& sens) {
  const std::vector<Dual> pd = multibody::seedDuals(p, sens);
  auto at = [&](int joint) {
    const auto& e = m.points()[m.joints()[static_cast<size_t>(joint)].at.u()].p0;
    return multibody::Vec2<Dual>(e.x.eval<Dual>(std::span<const Dual>(pd)), e.y.eval<Dual>(std::span<const Dual>(pd)));
  };
  return {at(s.O1), at(s.O2), at(s.A), at(s.B)};
}

}  // namespace

bool crankDriveReversed(const multibody::Model& m, const FourBarShape& s) {
  const auto& driver = m.drivers().front();
  return driver.kind == multibody::Driver::Kind::JointAngle && m.joints()[driver.joint.u()].i.value == s.crank_body;
}

bool FourBarLinks::grashof() const {
  const auto v = sorted(*this);
  return v[0] + v[3] <= v[1] + v[2];
}

std::string FourBarLinks::grashofClass() const {
  if (!grashof()) return "non-Grashof triple-rocker";
  const double s = std::min({ground, crank, coupler, rocker});
  if (crank == s) return "crank-rocker";
  if (ground == s) return "double-crank";
  if (coupler == s) return "double-rocker";
  return "rocker-crank";
}

Eigen::Vector2d FourBarLinks::crankRockerExcess() const {
  const auto v = sorted(*this);
  return {v[0] + v[3] - v[1] - v[2], crank - std::min({ground, coupler, rocker})};
}

Eigen::Vector2d FourBarLinks::crankRockerExcess(const Eigen::MatrixXd& dl, Eigen::MatrixXd& de) const {
  const double v[4] = {ground, crank, coupler, rocker};
  int order[4] = {0, 1, 2, 3};
  std::sort(order, order + 4, [&](int a, int b) { return v[a] < v[b]; });
  de.resize(2, dl.cols());
  de.row(0) = dl.row(order[0]) + dl.row(order[3]) - dl.row(order[1]) - dl.row(order[2]);
  int least = 0;  // the shortest of ground, coupler, rocker
  for (int k : {2, 3})
    if (v[k] < v[least]) least = k;
  de.row(1) = dl.row(1) - dl.row(least);
  return {v[order[0]] + v[order[3]] - v[order[1]] - v[order[2]], crank - v[least]};
}

std::optional<FourBarShape> fourBarShape(const multibody::Model& m) {
  if (m.bodies().size() != 4 || m.joints().size() != 4 || !m.prismatics().empty() || m.drivers().size() != 1)
    return std::nullopt;
  const auto& d = m.drivers().front();
  int crank = 0;
  if (d.kind == multibody::Driver::Kind::BodyAngle) crank = d.body.value;
  else if (d.kind == multibody::Driver::Kind::JointAngle) {
    const auto& j = m.joints()[d.joint.u()];
    if (j.i.value != 0 && j.j.value != 0) return std::nullopt;
    crank = j.i.value + j.j.value;
  } else {
    return std::nullopt;
  }
  FourBarShape s;
  s.crank_body = crank;
  std::vector<int> grounded;
  for (size_t k = 0; k < 4; ++k) {
    const auto& j = m.joints()[k];
    if (j.i.value == 0 || j.j.value == 0) grounded.push_back(static_cast<int>(k));
  }
  if (grounded.size() != 2) return std::nullopt;
  auto other = [&](int joint) {
    const auto& j = m.joints()[static_cast<size_t>(joint)];
    return j.i.value == 0 ? j.j.value : j.i.value;
  };
  if (other(grounded[0]) == crank) s.O1 = grounded[0], s.O2 = grounded[1];
  else if (other(grounded[1]) == crank) s.O1 = grounded[1], s.O2 = grounded[0];
  else return std::nullopt;
  s.rocker_body = other(s.O2);
  if (s.rocker_body == crank) return std::nullopt;
  s.coupler_body = 6 - crank - s.rocker_body;  // bodies 1, 2, 3
  for (size_t k = 0; k < 4; ++k) {
    const auto& j = m.joints()[k];
    const int a = j.i.value, b = j.j.value;
    auto joins = [&](int x, int y) { return (a == x && b == y) || (a == y && b == x); };
    if (joins(crank, s.coupler_body)) s.A = static_cast<int>(k);
    else if (joins(s.coupler_body, s.rocker_body)) s.B = static_cast<int>(k);
    else if (static_cast<int>(k) != s.O1 && static_cast<int>(k) != s.O2) return std::nullopt;
  }
  if (s.A == s.B) return std::nullopt;
  return s;
}

FourBarLinks fourBarLinks(const multibody::Model& m, const FourBarShape& s, std::span<const double> p,
                          const std::vector<int>& sens, Eigen::MatrixXd* d) {
  const auto [O1, O2, A, B] = jointsAt(m, s, p, sens);
  auto length = [](const multibody::Vec2<Dual>& a, const multibody::Vec2<Dual>& b) {
    const multibody::Vec2<Dual> v = b - a;
    return Dual(sqrt(v.x() * v.x() + v.y() * v.y()));
  };
  const Dual L[4] = {length(O1, O2), length(O1, A), length(A, B), length(O2, B)};
  if (d) {
    const auto ns = static_cast<Eigen::Index>(sens.size());
    d->setZero(4, ns);
    for (int r = 0; r < 4; ++r)
      if (L[r].derivatives().size() == ns) d->row(r) = L[r].derivatives().transpose();
  }
  return {L[0].value(), L[1].value(), L[2].value(), L[3].value()};
}

std::array<double, 2> crankTravel(const multibody::Model& m, const FourBarShape& s) {
  const auto& driver = m.drivers().front();
  const bool reversed = crankDriveReversed(m, s);
  const auto& sp = m.span();
  const double f0 = driver.law.derivative(0, sp.t0);
  std::array<double, 2> travel{0.0, 0.0};
  const int n = 4096;
  for (int k = 0; k <= n; ++k) {
    const double turn = (reversed ? -1.0 : 1.0) * (driver.law.derivative(0, sp.t0 + (sp.t1 - sp.t0) * k / n) - f0);
    travel[0] = std::min(travel[0], turn), travel[1] = std::max(travel[1], turn);
  }
  return travel;
}

Eigen::Vector2d transmissionCosines(const multibody::Model& m, const FourBarShape& s, std::span<const double> p,
                                    const std::array<double, 2>& travel, const std::vector<int>& sens,
                                    Eigen::MatrixXd* d) {
  const auto [O1, O2, A, B] = jointsAt(m, s, p, sens);
  auto length = [](const multibody::Vec2<Dual>& v) { return Dual(sqrt(v.x() * v.x() + v.y() * v.y())); };
  const multibody::Vec2<Dual> crank = A - O1, ground = O2 - O1;
  const Dual a = length(crank), b = length(B - A), c = length(B - O2), g = length(ground);
  // the crank's angle from the ground line at t0, then the travel's extremes of cos theta
  const Dual theta0 = atan2(ground.x() * crank.y() - ground.y() * crank.x(), ground.x() * crank.x() + ground.y() * crank.y());
  const double t0 = theta0.value(), lo = t0 + travel[0], hi = t0 + travel[1];
  auto contains = [&](double angle) {  // angle + 2 pi k within [lo, hi] for some k
    return std::floor((hi - angle) / (2 * M_PI)) >= std::ceil((lo - angle) / (2 * M_PI));
  };
  const Dual cLo = cos(theta0 + travel[0]), cHi = cos(theta0 + travel[1]);
  const Eigen::VectorXd none = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(sens.size()));
  const Dual cosMax = contains(0.0) ? Dual(1.0, none) : (cLo.value() > cHi.value() ? cLo : cHi);
  const Dual cosMin = contains(M_PI) ? Dual(-1.0, none) : (cLo.value() < cHi.value() ? cLo : cHi);
  auto mu = [&](const Dual& ct) { return Dual((b * b + c * c - a * a - g * g + 2.0 * a * g * ct) / (2.0 * b * c)); };
  const Dual least = mu(cosMin), greatest = mu(cosMax);
  if (d) {
    const auto ns = static_cast<Eigen::Index>(sens.size());
    d->setZero(2, ns);
    if (least.derivatives().size() == ns) d->row(0) = least.derivatives().transpose();
    if (greatest.derivatives().size() == ns) d->row(1) = greatest.derivatives().transpose();
  }
  return {least.value(), greatest.value()};
}

std::vector<std::string> PathDefects::warnings() const {
  std::vector<std::string> w;
  if (!order_ok) w.push_back("the points are not visited in their order within one cycle");
  if (!circuit_ok)
    w.push_back(closed_loop ? "the motion does not complete the cycle on one circuit" : "the motion does not complete its span");
  if (min_transmission_deg && *min_transmission_deg < 10.0) {
    std::ostringstream os;
    os << "near a dead centre: the smallest transmission angle is " << *min_transmission_deg
       << " deg (forces through the coupler barely turn the rocker there; --require min-transmission=DEG)";
    w.push_back(os.str());
  }
  if (grashof_margin && std::abs(*grashof_margin) < 0.02) {
    std::ostringstream os;
    os << "on the Grashof borderline: s + l and p + q differ by " << std::abs(*grashof_margin) * 100
       << " % of the longest link (a change point, where the linkage can switch branch; --require grashof-margin=F)";
    w.push_back(os.str());
  }
  return w;
}

std::string PathDefects::text() const {
  std::ostringstream os;
  os << "order " << (order_ok ? "kept" : "defect");
  if (closed_loop) os << (circuit_ok ? ", one circuit" : ", circuit defect");
  else if (!circuit_ok) os << ", the motion stops short";
  if (grashof) os << ", " << *grashof;
  if (min_transmission_deg) os << ", smallest transmission angle " << *min_transmission_deg << " deg";
  return os.str();
}

PathDefects pathDefects(const multibody::Model& m, std::span<const double> p, double order_excess) {
  PathDefects d;
  d.order_excess = order_excess;
  d.order_ok = order_excess <= 1e-12;
  multibody::SimulatorOptions o;
  o.record_bodies = true;
  multibody::Simulator sim(m, o);
  const multibody::SimulationResult r = sim.run(p);
  d.circuit_ok = r.summary.ok();
  // independent loops of the joint graph: its edges less its nodes (ground among them) plus one
  d.closed_loop = m.joints().size() + m.prismatics().size() >= m.bodies().size();
  const auto shape = fourBarShape(m);
  if (!shape) return d;
  const FourBarLinks links = fourBarLinks(m, *shape, p);
  d.grashof = links.grashofClass();
  {
    const auto v = sorted(links);
    d.grashof_margin = (v[1] + v[2] - v[0] - v[3]) / v[3];
  }
  d.grashof_crank = d.grashof == std::string("crank-rocker");
  // the transmission angle: between the coupler (A -> B) and the rocker (O2 -> B), folded into [0, 90] deg
  const auto g = multibody::evaluateGeometry<double>(m, p);
  auto world = [&](Eigen::Index k, int body, int joint) {
    const auto pt = m.joints()[static_cast<size_t>(joint)].at;
    const auto& s = g.s[static_cast<size_t>(m.attachment(BodyIndex(body), pt))];
    const Eigen::Index c = 3 * (body - 1);
    const double phi = r.q(k, c + 2);
    return Eigen::Vector2d(r.q(k, c) + std::cos(phi) * s.x() - std::sin(phi) * s.y(),
                           r.q(k, c + 1) + std::sin(phi) * s.x() + std::cos(phi) * s.y());
  };
  double least = 90.0;
  for (Eigen::Index k = 0; k < r.q.rows(); ++k) {
    const Eigen::Vector2d A = world(k, shape->coupler_body, shape->A), B = world(k, shape->coupler_body, shape->B);
    const Eigen::Vector2d O2 = world(k, shape->rocker_body, shape->O2);
    const Eigen::Vector2d u = B - A, v = B - O2;
    const double c = std::abs(u.dot(v)) / (u.norm() * v.norm());
    least = std::min(least, std::acos(std::min(1.0, c)) * 180.0 / M_PI);
  }
  d.min_transmission_deg = least;
  return d;
}

}  // namespace mechsynth::synth
