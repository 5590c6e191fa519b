#include "mechsynth/multibody/builder/model_builder.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "mechsynth/multibody/dae/constraints.hpp"
#include "mechsynth/multibody/dae/dof.hpp"
#include "mechsynth/multibody/elements/initial_rate.hpp"
#include "mechsynth/multibody/model/geometry.hpp"
#include "mechsynth/multibody/model/jet.hpp"

namespace mechsynth::multibody {

ModelBuilder::ModelBuilder() {
  m_.bodies_.push_back(Body{"ground", {}, std::nullopt});
  names_["body"].insert("ground");
}

void ModelBuilder::claimName(const std::string& kind, const std::string& name) {
  if (name.empty()) throw ModelError("empty name");
  if (!names_[kind].insert(name).second) throw ModelError("duplicate name '" + name + "'");
}

Expr ModelBuilder::addParameter(const std::string& name, double nominal, double lower, double upper, double step) {
  claimName("value", name);
  const std::string subject = "parameter:" + name;
  if (!(lower <= upper)) throw ModelError("parameter '" + name + "': empty range", subject);
  if (nominal < lower || nominal > upper)
    throw ModelError("parameter '" + name + "': nominal value outside its range", subject);
  if (step < 0.0) throw ModelError("parameter '" + name + "': negative grid step", subject);
  m_.parameters_.push_back({name, nominal, lower, upper, step});
  return Expr::parameter(static_cast<int>(m_.parameters_.size()) - 1);
}

PointIndex ModelBuilder::addPoint(const std::string& name, const PointExpr& p0) {
  claimName("value", name);
  m_.points_.push_back({name, p0});
  return PointIndex(static_cast<int>(m_.points_.size()) - 1);
}

BodyIndex ModelBuilder::addBody(const std::string& name, const std::vector<PointIndex>& points,
                                std::optional<MassProperties> mass) {
  claimName("body", name);
  if (points.size() < 2) throw ModelError("body '" + name + "' needs at least two points (they define its frame)");
  for (auto p : points)
    if (!p.valid() || p.u() >= m_.points_.size()) throw ModelError("body '" + name + "': unknown point");
  std::set<int> seen;
  for (auto p : points)
    if (!seen.insert(p.value).second)
      throw ModelError("body '" + name + "' lists point '" + m_.points_[p.u()].name + "' twice");
  m_.bodies_.push_back({name, points, std::move(mass)});
  return BodyIndex(static_cast<int>(m_.bodies_.size()) - 1);
}

JointIndex ModelBuilder::addRevolute(const std::string& name, PointIndex at, BodyIndex i, BodyIndex j) {
  return addJoint(RevoluteJoint{name, at, i, j});
}

DriverIndex ModelBuilder::addBodyAngleDriver(const std::string& name, BodyIndex body, MotionLaw law) {
  claimName("driver", name);
  if (!body.valid() || body.value == 0 || body.u() >= m_.bodies_.size())
    throw ModelError("driver '" + name + "': needs a moving body");
  m_.drivers_.push_back({name, Driver::Kind::BodyAngle, body, JointIndex(), PrismaticIndex(), std::move(law)});
  return DriverIndex(static_cast<int>(m_.drivers_.size()) - 1);
}

DriverIndex ModelBuilder::addJointAngleDriver(const std::string& name, JointIndex joint, MotionLaw law) {
  claimName("driver", name);
  if (!joint.valid() || joint.u() >= m_.joints().size()) throw ModelError("driver '" + name + "': unknown joint");
  m_.drivers_.push_back({name, Driver::Kind::JointAngle, BodyIndex(), joint, PrismaticIndex(), std::move(law)});
  return DriverIndex(static_cast<int>(m_.drivers_.size()) - 1);
}

PrismaticIndex ModelBuilder::addPrismatic(const std::string& name, PointIndex at, BodyIndex i, BodyIndex j,
                                          std::optional<Expr> angle, PointIndex toward) {
  return addJoint(PrismaticJoint{name, at, i, j, std::move(angle), toward, false});
}

PrismaticIndex ModelBuilder::addPinInSlot(const std::string& name, PointIndex at, BodyIndex i, BodyIndex j,
                                          std::optional<Expr> angle, PointIndex toward) {
  return addJoint(PrismaticJoint{name, at, i, j, std::move(angle), toward, true});
}

DriverIndex ModelBuilder::addSlideDriver(const std::string& name, PrismaticIndex joint, MotionLaw law) {
  claimName("driver", name);
  if (!joint.valid() || joint.u() >= m_.prismatics().size()) throw ModelError("driver '" + name + "': unknown prismatic joint");
  m_.drivers_.push_back({name, Driver::Kind::Slide, BodyIndex(), JointIndex(), joint, std::move(law)});
  return DriverIndex(static_cast<int>(m_.drivers_.size()) - 1);
}

void ModelBuilder::setGravity(const PointExpr& g) { m_.gravity_ = g; }

void ModelBuilder::addSpringDamper(SpringDamper s) {
  claimName("force", s.name);
  auto carries = [&](BodyIndex b, PointIndex p) {
    if (!b.valid() || b.u() >= m_.bodies_.size() || !p.valid() || p.u() >= m_.points_.size()) return false;
    if (b.value == 0) return true;
    const auto& pts = m_.bodies_[b.u()].points;
    return std::find(pts.begin(), pts.end(), p) != pts.end();
  };
  if (!carries(s.body_a, s.a) || !carries(s.body_b, s.b))
    throw ModelError("spring '" + s.name + "': each end must be a point of its body");
  m_.springs_.push_back(std::move(s));
}

void ModelBuilder::addTorque(const std::string& name, BodyIndex body, const Expr& value) {
  claimName("force", name);
  if (!body.valid() || body.value == 0 || body.u() >= m_.bodies_.size())
    throw ModelError("torque '" + name + "': needs a moving body");
  m_.torques_.push_back({name, body, value});
}

void ModelBuilder::addPointForce(PointForce f) {
  claimName("force", f.name);
  if (!f.body.valid() || f.body.value == 0 || f.body.u() >= m_.bodies_.size())
    throw ModelError("force '" + f.name + "': needs a moving body");
  const auto& pts = m_.bodies_[f.body.u()].points;
  if (!f.at.valid() || std::find(pts.begin(), pts.end(), f.at) == pts.end())
    throw ModelError("force '" + f.name + "': its point must be a point of its body");
  m_.forces_.push_back(std::move(f));
}

void ModelBuilder::addInitialRate(InitialRate r) {
  const bool known = (r.kind == Driver::Kind::BodyAngle && r.body.valid() && r.body.value > 0 &&
                      r.body.u() < m_.bodies_.size()) ||
                     (r.kind == Driver::Kind::JointAngle && r.joint.valid() && r.joint.u() < m_.joints().size()) ||
                     (r.kind == Driver::Kind::Slide && r.prismatic.valid() && r.prismatic.u() < m_.prismatics().size());
  if (!known) throw ModelError("initial rate: unknown moving body or joint");
  m_.rates_.push_back(std::move(r));
}

void ModelBuilder::addOutput(PointIndex p) {
  if (!p.valid() || p.u() >= m_.points_.size()) throw ModelError("output: unknown point");
  m_.outputs_.push_back(p);
}

void ModelBuilder::setSpan(TimeSpan span) {
  if (!(span.t1 > span.t0) || span.samples < 2) throw ModelError("time span: need t1 > t0 and at least 2 samples");
  m_.span_ = span;
}

void ModelBuilder::setLengthUnit(std::string unit) { m_.length_unit_ = std::move(unit); }

void ModelBuilder::setAngleUnit(std::string unit) {
  if (unit != "deg" && unit != "rad") throw ModelError("angle unit must be deg or rad");
  m_.angle_unit_ = std::move(unit);
}

namespace {
// RMS distance of the points from their centroid at t = 0 [length]; a
// single point's distance from the origin; 1 when even that is zero.
double lengthScaleOf(const Model& m, const std::vector<double>& p) {
  std::vector<double> work, xy(m.geometryTape().outputs());
  m.geometryTape().eval<double>(std::span<const double>(p), work, xy.data());
  const auto n = static_cast<Eigen::Index>(m.points().size());
  const Eigen::Map<const Eigen::Matrix<double, 2, Eigen::Dynamic>> pts(xy.data(), 2, n);
  const Eigen::Vector2d c = n > 1 ? Eigen::Vector2d(pts.rowwise().mean()) : Eigen::Vector2d::Zero();
  const double rms = std::sqrt((pts.colwise() - c).squaredNorm() / static_cast<double>(n));
  return rms > 0.0 && std::isfinite(rms) ? rms : 1.0;
}
}  // namespace

void ModelBuilder::assignRows(Model& m) {
  auto claim = [&](int kind, size_t index, int rows) {
    const int first = static_cast<int>(m.row_owner_.size());
    for (int c = 0; c < rows; ++c) m.row_owner_.push_back({kind, static_cast<int>(index), c});
    return first;
  };
  m.row_owner_.clear(), m.driver_row_.clear();
  JointKinds::forEach([&](auto kind) {  // the joints kind by kind, then the drivers
    using K = typename decltype(kind)::type;
    auto& first = m.joint_row_[JointKinds::position<K>()];
    first.clear();
    const auto& joints = m.joints<K>();
    for (size_t k = 0; k < joints.size(); ++k) first.push_back(claim(JointKinds::position<K>(), k, joints[k].rows()));
  });
  for (size_t k = 0; k < m.drivers_.size(); ++k)
    m.driver_row_.push_back(claim(Model::RowOwner::kDriver, k, AngleDriverConstraint::kRows));
}

namespace {
// f(body, point) for every end of every joint, kind by kind.
template <class F>
void forEachJointEnd(const Model& m, F&& f) {
  JointKinds::forEach([&](auto kind) {
    for (const auto& j : m.joints<typename decltype(kind)::type>()) j.forEachEnd(f);
  });
}
}  // namespace

namespace {

// Redundant rows may stay only if they hold along every motion the others
// allow: from q0, each direction those others leave free (and, for drivers,
// a step in time) is followed back onto them by Newton's method, and the
// redundant rows must hold there too. A conflicting row (a third crank 61 mm
// where the others are 60) is off by the step's first order; one that holds
// to its rounding, by 1e-15 of the model's size.
void checkRedundantRowsHold(const Model& m, const Constraints& all, const GeometryT<double>& g,
                            const std::vector<int>& redundant) {
  const int nq = m.nq(), nc = m.nc();
  std::vector<char> dropped(static_cast<size_t>(nc), 0);
  for (int r : redundant) dropped[static_cast<size_t>(r)] = 1;
  std::vector<int> kept;
  for (int r = 0; r < nc; ++r)
    if (!dropped[static_cast<size_t>(r)]) kept.push_back(r);
  const double L = m.lengthScale();
  // coordinates scaled to lengths (angles times L), so that steps and kernels mix no units
  Eigen::VectorXd scale = Eigen::VectorXd::Ones(nq);
  for (int k = 2; k < nq; k += 3) scale(k) = 1.0 / L;
  auto jacobian = [&](const Eigen::VectorXd& q) {
    Eigen::MatrixXd J = constraintJacobian(all, g, q.data());
    Eigen::MatrixXd K(kept.size(), nq);
    for (size_t i = 0; i < kept.size(); ++i) K.row(static_cast<Eigen::Index>(i)) = J.row(kept[i]);
    return Eigen::MatrixXd(K * scale.asDiagonal());
  };
  auto residual = [&](const Eigen::VectorXd& q, double t) {
    Frames<double> f;
    all.frames(q.data(), f);
    Eigen::VectorXd phi(nc);
    all.phi(g, q.data(), f, t, phi.data());
    return phi;
  };
  const double t0 = m.span().t0, span = m.span().t1 - m.span().t0;
  const Eigen::MatrixXd K0 = jacobian(g.q0);
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(K0);
  std::vector<std::pair<Eigen::VectorXd, double>> trials;  // start and time
  const Eigen::MatrixXd free = lu.kernel();
  if (lu.rank() < nq)
    for (Eigen::Index c = 0; c < free.cols(); ++c)
      trials.emplace_back(g.q0 + 1e-3 * L * scale.asDiagonal() * free.col(c).normalized(), t0);
  if (!m.drivers().empty()) trials.emplace_back(g.q0, t0 + 1e-3 * span);
  for (const auto& [start, t] : trials) {
    Eigen::VectorXd q = start;
    for (int it = 0; it < 20; ++it) {  // Gauss-Newton, least change: onto the kept rows
      const Eigen::VectorXd phi = residual(q, t);
      Eigen::VectorXd phi_kept(kept.size());
      for (size_t i = 0; i < kept.size(); ++i) phi_kept(static_cast<Eigen::Index>(i)) = phi(kept[i]);
      if (phi_kept.cwiseAbs().maxCoeff() < 1e-14 * L) break;
      const Eigen::MatrixXd K = jacobian(q);
      q -= scale.asDiagonal() * (K.transpose() * (K * K.transpose()).ldlt().solve(phi_kept));
    }
    const Eigen::VectorXd phi = residual(q, t);
    const std::vector<char> length_row = lengthRows(all, g, q.data());  // angle rows measured at the model's size
    std::string names;
    for (int r : redundant) {
      if (std::abs(phi(r)) * (length_row[static_cast<size_t>(r)] ? 1.0 : L) > 1e-9 * L)
        names += (names.empty() ? "" : ", ") + m.constraintName(r);
    }
    if (!names.empty())
      throw ModelError("redundant or conflicting constraints: " + names +
                           " (they depend on the others and do not hold once the mechanism moves)",
                       m.constraintSubject(redundant.front()));
  }
}

// Initial rates belong to a dynamic analysis, and with the constraints'
// velocity rows they must be independent (no more rates than degrees of
// freedom, none the constraints fix already): [Phi_q; R] of full row rank.
void checkInitialRates(const Model& m) {
  if (m.initialRates().empty()) return;
  if (m.analysis() != Analysis::Dynamic)
    throw ModelError("initial rates need a dynamic analysis; this model's drivers prescribe its whole motion", "rate:0");
  const std::vector<double> p0 = m.nominal();
  const auto g = evaluateGeometry<double>(m, std::span<const double>(p0));
  const Constraints c(m);
  const int nc = c.nc(), nr = static_cast<int>(m.initialRates().size());
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(nc + nr, m.nq());
  C.topRows(nc) = constraintJacobian(c, g, g.q0.data());
  Frames<double> fr;
  c.frames(g.q0.data(), fr);
  for (int r = 0; r < nr; ++r) {
    const InitialRateRow row(m, m.initialRates()[static_cast<size_t>(r)], r);
    row.forEachColumn(g, g.q0.data(), fr, [&](int col, double v) { C(nc + r, col) += v; });
    Eigen::FullPivLU<Eigen::MatrixXd> lu(C.topRows(nc + r + 1).transpose());
    lu.setThreshold(1e-9);
    if (lu.rank() < nc + r + 1)
      throw ModelError("this initial rate is fixed by the constraints or the rates before it (the model has " +
                           std::to_string(m.dof()) + " degree(s) of freedom)",
                       "rate:" + std::to_string(r));
  }
}

}  // namespace

void ModelBuilder::carryOnGround(Model& m) {
  auto& ground = m.bodies_[0].points;
  std::set<int> on_ground;  // ground's points, for a linear count of ground joints
  for (auto p : ground) on_ground.insert(p.value);
  auto addGround = [&](PointIndex p) {
    if (on_ground.insert(p.value).second) ground.push_back(p);
  };
  forEachJointEnd(m, [&](BodyIndex b, PointIndex p) {
    if (b.value == 0) addGround(p);
  });
  for (const auto& s : m.springs_) {
    if (s.body_a.value == 0) addGround(s.a);
    if (s.body_b.value == 0) addGround(s.b);
  }
}

void ModelBuilder::checkConnected(const Model& m) {
  const size_t nb = m.bodies_.size();
  std::vector<char> joined(nb, 0);
  forEachJointEnd(m, [&](BodyIndex b, PointIndex) { joined[b.u()] = 1; });
  for (size_t b = 1; b < nb; ++b)
    if (!joined[b])
      throw ModelError("body '" + m.bodies_[b].name + "' is not connected by any joint", "body:" + m.bodies_[b].name);
  for (auto p : m.outputs_) {
    const bool carried = std::any_of(m.bodies_.begin() + 1, m.bodies_.end(), [&](const Body& b) {
      return std::find(b.points.begin(), b.points.end(), p) != b.points.end();
    });
    if (!carried)
      throw ModelError("output point '" + m.points_[p.u()].name + "' is not on a moving body",
                       "point:" + m.points_[p.u()].name);
  }
}

void ModelBuilder::attachPoints(Model& m) {
  m.attachment_of_.clear();
  auto attach = [&](BodyIndex b, PointIndex p) {
    if (m.attachment_of_.emplace(static_cast<std::uint64_t>(b.u()) << 32 | p.u(), static_cast<int>(m.attachments_.size()))
            .second)
      m.attachments_.push_back({b, p});
  };
  for (size_t b = 0; b < m.bodies_.size(); ++b)
    for (auto p : m.bodies_[b].points) attach(BodyIndex(static_cast<int>(b)), p);
  // A joint's point rides on both its bodies, which need not list it (a
  // prismatic joint's guide: listing it would move its centre of mass).
  forEachJointEnd(m, attach);
}

void ModelBuilder::centreFrames(Model& m) {
  for (size_t b = 1; b < m.bodies_.size(); ++b) {
    const auto& body = m.bodies_[b];
    if (!body.mass)
      throw ModelError("body '" + body.name + "' needs a mass and inertia: the model has " + std::to_string(m.dof_) +
                           " degree(s) of freedom left by its joints and drivers, so it is analysed dynamically"
                           " (add " + std::to_string(m.dof_) + " driver(s) for kinematic analysis)",
                       "body:" + body.name);
    if (body.mass->com) {
      m.frame_origin_[b] = *body.mass->com;
    } else {
      PointExpr sum = m.points_[body.points[0].u()].p0;
      for (size_t k = 1; k < body.points.size(); ++k) sum = sum + m.points_[body.points[k].u()].p0;
      m.frame_origin_[b] = sum / Expr(static_cast<double>(body.points.size()));
    }
  }
  m.compileGeometry();
}

Model ModelBuilder::build() const {
  Model m = m_;
  const size_t nb = m.bodies_.size();
  if (nb < 2) throw ModelError("the model has no moving body");
  if (nb - 1 > kMaxBodies)
    throw ModelError("the model has " + std::to_string(nb - 1) + " moving bodies; mechsynth analyses at most " +
                     std::to_string(kMaxBodies));
  carryOnGround(m);  // every point that a ground joint or spring uses
  checkConnected(m);
  attachPoints(m);  // every point of every body, found by (body, point)

  // Rank analysis at the nominal parameters with kinematic frames (the rank
  // does not depend on where the frames sit).
  m.frame_origin_.assign(nb, PointExpr{0.0, 0.0});
  for (size_t b = 1; b < nb; ++b) m.frame_origin_[b] = m.points_[m.bodies_[b].points[0].u()].p0;
  m.compileGeometry();
  const std::vector<double> p0 = m.nominal();
  const auto g = evaluateGeometry<double>(m, std::span<const double>(p0));
  if (!g.degenerate.empty()) throw ModelError(g.degenerate + " at the nominal parameters", g.degenerate_subject);
  m.length_scale_ = lengthScaleOf(m, p0);
  assignRows(m);
  const Constraints all = Constraints::allRows(m);
  const DofReport dof = analyseDof(all, g);
  if (!dof.redundant.empty()) {
    checkRedundantRowsHold(m, all, g, dof.redundant);
    m.redundant_rows_ = dof.redundant;
  }
  m.dof_ = dof.dof;
  m.analysis_ = dof.dof == 0 ? Analysis::Kinematic : Analysis::Dynamic;
  if (m.analysis_ == Analysis::Dynamic) centreFrames(m);  // frames at the centres of mass
  checkInitialRates(m);
  return m;
}

}  // namespace mechsynth::multibody
