// The planar multibody model: parameters, points, bodies, joints, drivers,
// forces and outputs, validated once by ModelBuilder::build() (builder/) into an
// immutable Model (no half-built model can exist).
//
// Coordinates are absolute: each moving body b has q_b = (x, y, phi), the
// world position of its frame origin and the angle of its x axis [length
// unit, rad]. Ground is body 0 and carries no coordinates. A body's x axis
// points from its first listed point to its second; its origin is its first
// point for kinematic analysis and its centre of mass for dynamic analysis
// (so that the mass matrix is constant and diagonal).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <tuple>
#include <type_traits>
#include <unordered_map>
#include <vector>

#include "mechsynth/multibody/model/expression.hpp"

namespace mechsynth::multibody {

/// An index that cannot be confused with an index of another kind.
template <class Tag>
struct Index {
  int value = -1;
  constexpr Index() = default;
  constexpr explicit Index(int v) : value(v) {}
  constexpr bool valid() const { return value >= 0; }
  constexpr size_t u() const { return static_cast<size_t>(value); }
  friend constexpr bool operator==(Index a, Index b) { return a.value == b.value; }
};
using ParamIndex = Index<struct ParamTag>;
using PointIndex = Index<struct PointTag>;
using BodyIndex = Index<struct BodyTag>;
using DriverIndex = Index<struct DriverTag>;
// A joint's index is typed by its kind (below).
struct RevoluteJoint;
struct PrismaticJoint;
struct GearPair;
using JointIndex = Index<RevoluteJoint>;
using PrismaticIndex = Index<PrismaticJoint>;
using GearIndex = Index<GearPair>;

inline constexpr BodyIndex kGround{0};

/// Thrown by ModelBuilder for an invalid model. `subject` names the element
/// at fault as "kind:name" (kind: parameter, point, body, joint, driver,
/// force), so that a file reader can point at its line.
struct ModelError : std::runtime_error {
  explicit ModelError(const std::string& message, std::string subject_ = "")
      : std::runtime_error(message), subject(std::move(subject_)) {}
  std::string subject;
};

struct Parameter {
  std::string name;
  double nominal = 0.0;  ///< value used when none is given [its unit]
  double lower = 0.0;    ///< range lower bound
  double upper = 0.0;    ///< range upper bound
  double step = 0.0;     ///< grid step (0: no grid)
};

struct Point {
  std::string name;
  PointExpr p0;  ///< world position at t = 0 [length unit]
};

// Physical quantities (masses, inertias, stiffnesses, dampings, torques,
// forces, gravity, initial rates) are expressions of the parameters like the
// geometry, so that a stiffness can be identified as a length can; a model's
// equations read their values, and their derivatives, from the geometry.

struct MassProperties {
  Expr mass;     ///< [mass unit]
  Expr inertia;  ///< about the centre of mass [mass unit * length unit^2]
  std::optional<PointExpr> com;  ///< centre of mass at t = 0; default: centroid of the points
};

struct Body {
  std::string name;
  std::vector<PointIndex> points;  ///< carried points; the first two define the frame
  std::optional<MassProperties> mass;
};

// The joint kinds. Each says what the model's bookkeeping needs of it: its
// keyword, its constraint rows and their names, and the (body, point) pairs
// its rows read (ground carries such a point; the body need not list it).
// Its equations are its element in elements/, its statement is read and
// written in format/linkage_statements.cpp; JointKinds lists them all.

struct RevoluteJoint {
  static constexpr const char* kSubject = "joint";  ///< ModelError's "kind:name"
  std::string name;
  PointIndex at;
  BodyIndex i, j;  ///< the two bodies (either may be ground)
  const char* kind() const { return "revolute"; }
  int rows() const { return 2; }
  const char* rowName(int c) const { return c ? "y" : "x"; }
  template <class F>
  void forEachEnd(F&& f) const { f(i, at), f(j, at); }
};

/// Body j slides on body i along an axis fixed in body i, through the point
/// `at` (which both bodies carry at t = 0): without turning relative to it (a
/// prismatic joint), or turning freely about `at` (a pin in a straight slot).
struct PrismaticJoint {
  std::string name;
  PointIndex at;
  BodyIndex i, j;  ///< the guide and the slider (either may be ground)
  /// The axis at t = 0: its direction's angle in the world [rad], or (when
  /// empty) the line from `at` toward the point `toward`.
  std::optional<Expr> angle;
  PointIndex toward;
  bool turns = false;  ///< a pin in a slot: body j turns about `at` (no rotation lock)
  static constexpr const char* kSubject = "prismatic";
  const char* kind() const { return turns ? "slot" : "prismatic"; }
  int rows() const { return turns ? 1 : 2; }  ///< the lock (unless it turns), then across the axis
  const char* rowName(int c) const { return c || turns ? "across the axis" : "rotation"; }
  template <class F>
  void forEachEnd(F&& f) const { f(i, at), f(j, at); }
};

/// Body b turns `ratio` times as fast as body a, both relative to the
/// carrier: gears in mesh (a negative ratio for external teeth), a belt or a
/// chain (a positive one). One row on the three angles; it joins no points.
struct GearPair {
  static constexpr const char* kSubject = "gear";
  std::string name;
  BodyIndex a, b;
  BodyIndex carrier = BodyIndex(0);  ///< ground, or the arm both gears turn on
  double ratio = -1.0;               ///< (omega_b - omega_c) / (omega_a - omega_c)
  const char* kind() const { return "gear"; }
  int rows() const { return 1; }
  const char* rowName(int) const { return "angles"; }
  template <class F>
  void forEachEnd(F&&) const {}
};

/// A list of element kinds, visited in its order (their rows come in it).
template <class... Kinds>
struct KindList {
  static constexpr int size = sizeof...(Kinds);
  /// f(std::type_identity<K>()) for each kind K in order.
  template <class F>
  static void forEach(F&& f) { (f(std::type_identity<Kinds>()), ...); }
  /// The place of kind K in the list.
  template <class K>
  static constexpr int position() {
    int i = 0, found = -1;
    ((std::is_same_v<K, Kinds> ? (found = i, ++i) : ++i), ...);
    return found;
  }
  using Vectors = std::tuple<std::vector<Kinds>...>;  ///< one array per kind
};

using JointKinds = KindList<RevoluteJoint, PrismaticJoint, GearPair>;

/// Prescribed motion f(t) [rad]; a driver imposes angle(t) = angle(0) + f(t) - f(0).
struct MotionLaw {
  enum class Kind { ConstantSpeed, Polynomial, Harmonic, Expression } kind = Kind::ConstantSpeed;
  /// ConstantSpeed: {omega [rad/s]}; Polynomial: {c0, c1, ...} with f = sum c_k t^k;
  /// Harmonic: {amplitude [rad], omega [rad/s], phase [rad]} with f = a sin(omega t + phase).
  std::vector<double> c;
  /// Expression: f(t) with t as parameter 0 and no other parameter [rad].
  std::optional<Expr> f;
  std::shared_ptr<const ExprTape> tape;  ///< f compiled once (evaluated every residual)

  static MotionLaw constantSpeed(double omega) { return {Kind::ConstantSpeed, {omega}, std::nullopt, nullptr}; }
  static MotionLaw polynomial(std::vector<double> coefficients) {
    return {Kind::Polynomial, std::move(coefficients), std::nullopt, nullptr};
  }
  static MotionLaw harmonic(double amplitude, double omega, double phase) {
    return {Kind::Harmonic, {amplitude, omega, phase}, std::nullopt, nullptr};
  }
  /// f(t) given as an expression in t = Expr::parameter(0).
  static MotionLaw expression(Expr f) {
    auto tape = std::make_shared<const ExprTape>(std::vector<Expr>{f});
    return {Kind::Expression, {}, std::move(f), std::move(tape)};
  }
  /// d^k f / dt^k at t, k = 0, 1, 2.
  double derivative(int k, double t) const;
};

struct Driver {
  std::string name;
  enum class Kind { BodyAngle, JointAngle, Slide } kind = Kind::BodyAngle;
  BodyIndex body;    ///< BodyAngle: the driven body's absolute angle
  JointIndex joint;  ///< JointAngle: angle of body j relative to body i of this joint
  PrismaticIndex prismatic;  ///< Slide: body j's travel along this joint's axis from t = 0 [length]
  MotionLaw law;
};

/// Point-to-point spring-damper; tension f = k (L - L0) + c dL/dt acts along the line.
struct SpringDamper {
  std::string name;
  PointIndex a, b;
  BodyIndex body_a, body_b;
  Expr stiffness;  ///< [force unit / length unit]
  Expr damping;    ///< [force unit * s / length unit]
  std::optional<Expr> free_length;  ///< default: the distance at t = 0
};

struct Torque {
  std::string name;
  BodyIndex body;
  Expr value;  ///< constant torque [force unit * length unit]
};

/// A constant force at a point of a moving body, fixed in the world's axes
/// or in the body's own (turning with it).
struct PointForce {
  std::string name;
  BodyIndex body;
  PointIndex at;
  PointExpr value;  ///< [force unit]
  bool in_body_frame = false;
};

/// A prescribed rate at the start of a dynamic analysis: a body's angular
/// velocity or a revolute joint's relative one [rad/s], or a prismatic
/// joint's slide rate [length unit/s]. The initial velocities are the ones
/// of least kinetic energy that satisfy the constraints and these rates.
struct InitialRate {
  Driver::Kind kind = Driver::Kind::BodyAngle;  ///< what it sets, as a driver would drive it
  BodyIndex body;
  JointIndex joint;
  PrismaticIndex prismatic;
  Expr value;
};

/// Where each physical quantity sits among the geometry's physical values
/// (GeometryT::physical), fixed at build(): each moving body's mass and
/// inertia (zero without mass), each spring's stiffness and damping, each
/// torque, gravity (x, y), each point force (x, y), each initial rate.
struct PhysicalLayout {
  int springs = 0, torques = 0, gravity = 0, forces = 0, rates = 0, size = 0;
  static int mass(int moving_body) { return 2 * moving_body; }
  static int inertia(int moving_body) { return 2 * moving_body + 1; }
  int stiffness(int k) const { return springs + 2 * k; }
  int damping(int k) const { return springs + 2 * k + 1; }
  int torque(int k) const { return torques + k; }
  int force(int k) const { return forces + 2 * k; }
  int rate(int k) const { return rates + k; }
};

struct TimeSpan {
  double t0 = 0.0, t1 = 1.0;  ///< [s]
  int samples = 101;          ///< output instants, t0 and t1 included
};

enum class Analysis { Kinematic, Dynamic };

/// One (body, point) pair: the point's coordinates in the body frame are a
/// geometry quantity evaluated from the parameters.
struct Attachment {
  BodyIndex body;
  PointIndex point;
};

/// The most moving bodies a model may have: its analysis is sparse (a chain
/// of 4,097 bodies builds and simulates in about a second, bench scaling),
/// and what a run records is bounded by kRecordingBudget.
inline constexpr size_t kMaxBodies = 100000;

class ModelBuilder;

class Model {
 public:
  const std::vector<Parameter>& parameters() const { return parameters_; }
  const std::vector<Point>& points() const { return points_; }
  const std::vector<Body>& bodies() const { return bodies_; }  ///< bodies()[0] is ground
  /// The joints of kind K (JointKinds), in the order they were added.
  template <class K>
  const std::vector<K>& joints() const { return std::get<std::vector<K>>(joints_); }
  const std::vector<RevoluteJoint>& joints() const { return joints<RevoluteJoint>(); }
  const std::vector<PrismaticJoint>& prismatics() const { return joints<PrismaticJoint>(); }
  const std::vector<Driver>& drivers() const { return drivers_; }
  const std::vector<SpringDamper>& springs() const { return springs_; }
  const std::vector<Torque>& torques() const { return torques_; }
  const std::vector<PointForce>& forces() const { return forces_; }
  const std::vector<InitialRate>& initialRates() const { return rates_; }
  const PointExpr& gravity() const { return gravity_; }  ///< [length unit / s^2]
  /// Whether the model names a gravity other than the constant zero.
  bool hasGravity() const { return !(gravity_.x.isConstant() && gravity_.y.isConstant() && gravityAt({}).isZero()); }
  /// Gravity at the parameters p.
  Eigen::Vector2d gravityAt(std::span<const double> p) const {
    return {gravity_.x.eval<double>(p), gravity_.y.eval<double>(p)};
  }
  const std::vector<PointIndex>& outputs() const { return outputs_; }
  /// The column of SimulationResult::points (and dpoints) holding the x of
  /// the output point named `point` (its y is the next); nullopt if the
  /// model outputs no point of that name.
  std::optional<int> outputColumn(const std::string& point) const;
  const TimeSpan& span() const { return span_; }
  const std::string& lengthUnit() const { return length_unit_; }
  /// The unit angles are shown in ("deg" or "rad"); internally always radians.
  const std::string& angleUnit() const { return angle_unit_; }

  /// The model's size [length]: the RMS distance of its points from their
  /// centroid at t = 0 and the nominal parameters. Default absolute
  /// tolerances scale with it, so that a model's accuracy does not depend on
  /// the unit its lengths are written in.
  double lengthScale() const { return length_scale_; }

  Analysis analysis() const { return analysis_; }
  int dof() const { return dof_; }  ///< degrees of freedom left by joints and drivers
  int nq() const { return 3 * (static_cast<int>(bodies_.size()) - 1); }  ///< body coordinates
  int nc() const { return static_cast<int>(row_owner_.size()); }  ///< constraint rows
  int np() const { return static_cast<int>(parameters_.size()); }

  std::vector<double> nominal() const;
  std::vector<std::string> parameterNames() const;
  std::optional<ParamIndex> findParameter(const std::string& name) const;
  std::optional<PointIndex> findPoint(const std::string& name) const;
  std::optional<BodyIndex> findBody(const std::string& name) const;

  // Derived layout, fixed at build().
  const std::vector<Attachment>& attachments() const { return attachments_; }
  int attachment(BodyIndex b, PointIndex p) const;  ///< index in attachments(), -1 if none
  /// The first constraint row of a joint or a driver (each element's rows
  /// are consecutive; the row counts are the elements' own, see elements/).
  template <class K>
  int jointRow(Index<K> j) const { return joint_row_[JointKinds::position<K>()].at(j.u()); }
  int driverRow(DriverIndex d) const { return driver_row_.at(d.u()); }
  int prismaticRow(PrismaticIndex k) const { return jointRow(k); }
  /// The element that owns constraint row r.
  struct RowOwner {
    static constexpr int kDriver = JointKinds::size;
    int kind = 0;       ///< its kind's place in JointKinds, or kDriver
    int index = 0;      ///< its index among the joints of its kind, or the drivers
    int component = 0;  ///< which of its rows (the kind's rowName)
  };
  const RowOwner& rowOwner(int row) const { return row_owner_.at(static_cast<size_t>(row)); }
  /// Rows that depend on the others and hold along every motion (a
  /// parallelogram's third crank): found at build time, left out of every
  /// solve (Constraints numbers the others), ascending.
  const std::vector<int>& redundantRows() const { return redundant_rows_; }
  /// The name of constraint row r (e.g. "revolute A (x)", "driver crank").
  std::string constraintName(int row) const;
  /// "joint:name" or "driver:name" of the element owning row r (ModelError's subject).
  std::string constraintSubject(int row) const;
  /// Every point (x, y), then every moving body's frame origin (x, y), every
  /// given spring free length, every prismatic axis angle given, then the
  /// physical values (physicalLayout()), compiled into one program.
  const ExprTape& geometryTape() const { return geometry_tape_; }
  const PhysicalLayout& physicalLayout() const { return physical_layout_; }

 private:
  friend class ModelBuilder;
  std::vector<Parameter> parameters_;
  std::vector<Point> points_;
  std::vector<Body> bodies_;
  JointKinds::Vectors joints_;
  std::vector<Driver> drivers_;
  std::vector<SpringDamper> springs_;
  std::vector<Torque> torques_;
  std::vector<PointForce> forces_;
  std::vector<InitialRate> rates_;
  PointExpr gravity_{0.0, 0.0};
  std::vector<PointIndex> outputs_;
  TimeSpan span_;
  std::string length_unit_ = "mm";
  std::string angle_unit_ = "rad";

  Analysis analysis_ = Analysis::Kinematic;
  int dof_ = 0;
  double length_scale_ = 1.0;
  std::vector<int> joint_row_[JointKinds::size], driver_row_;  // each element's first row
  std::vector<RowOwner> row_owner_;
  std::vector<int> redundant_rows_;
  std::vector<Attachment> attachments_;
  std::unordered_map<std::uint64_t, int> attachment_of_;  // (body << 32 | point) -> attachment
  std::vector<PointExpr> frame_origin_;
  ExprTape geometry_tape_;
  PhysicalLayout physical_layout_;
  void compileGeometry();
};

}  // namespace mechsynth::multibody
