// ModelBuilder: the one way to make a Model. Each add names an element and
// returns its index; build() validates the whole (names, references,
// geometry at the nominal parameters, the rank of the constraint Jacobian:
// redundant rows are named, the degrees of freedom choose kinematic or
// dynamic analysis, a dynamic model needs every body's mass) and assigns
// each element's constraint rows. It sits above the model, its elements and
// its equations because validating needs all three.
#pragma once

#include <map>
#include <unordered_set>

#include "mechsynth/multibody/dae/constraints.hpp"

namespace mechsynth::multibody {

/// Builds and validates a Model. Every add returns the new element's index.
class ModelBuilder {
 public:
  ModelBuilder();
  Expr addParameter(const std::string& name, double nominal, double lower, double upper, double step = 0.0);
  PointIndex addPoint(const std::string& name, const PointExpr& p0);
  /// The world position expression of a point at t = 0.
  const PointExpr& point(PointIndex p) const { return m_.points_.at(p.u()).p0; }
  /// The points a body added so far carries.
  const std::vector<PointIndex>& bodyPoints(BodyIndex b) const { return m_.bodies_.at(b.u()).points; }
  BodyIndex addBody(const std::string& name, const std::vector<PointIndex>& points,
                    std::optional<MassProperties> mass = std::nullopt);
  /// A joint of any kind in JointKinds, checked by its element (ElementOf<K>::fault).
  template <class K>
  Index<K> addJoint(K joint) {
    claimName(K::kSubject, joint.name);
    if (const std::string fault = ElementOf<K>::type::fault(m_, joint); !fault.empty())
      throw ModelError(std::string(joint.kind()) + " '" + joint.name + "'" + fault);
    auto& joints = std::get<std::vector<K>>(m_.joints_);
    joints.push_back(std::move(joint));
    return Index<K>(static_cast<int>(joints.size()) - 1);
  }
  JointIndex addRevolute(const std::string& name, PointIndex at, BodyIndex i, BodyIndex j);
  DriverIndex addBodyAngleDriver(const std::string& name, BodyIndex body, MotionLaw law);
  DriverIndex addJointAngleDriver(const std::string& name, JointIndex joint, MotionLaw law);
  /// Body j slides on body i along an axis through `at`: at `angle` [rad,
  /// world, t = 0] or, without one, toward the point `toward`.
  PrismaticIndex addPrismatic(const std::string& name, PointIndex at, BodyIndex i, BodyIndex j,
                              std::optional<Expr> angle, PointIndex toward = PointIndex());
  /// A pin of body j at `at` in a straight slot of body i along the same
  /// axis: j slides along it and turns about `at` (one constraint row).
  PrismaticIndex addPinInSlot(const std::string& name, PointIndex at, BodyIndex i, BodyIndex j,
                              std::optional<Expr> angle, PointIndex toward = PointIndex());
  /// The slide of a prismatic joint's body j along its axis: law(t) - law(0) [length].
  DriverIndex addSlideDriver(const std::string& name, PrismaticIndex joint, MotionLaw law);
  void setGravity(const PointExpr& g);
  void addSpringDamper(SpringDamper spring);
  void addTorque(const std::string& name, BodyIndex body, const Expr& value);
  /// A constant force at a point the body carries.
  void addPointForce(PointForce force);
  /// An initial rate of a dynamic analysis (refused by build() for a kinematic one).
  void addInitialRate(InitialRate rate);
  void addOutput(PointIndex p);
  void setSpan(TimeSpan span);
  void setLengthUnit(std::string unit);
  void setAngleUnit(std::string unit);  ///< "deg" or "rad": how angles are shown

  /// Validates and returns the model; throws ModelError naming what is wrong.
  Model build() const;

 private:
  // Names are unique within a kind: parameters and points share one
  // namespace ("value": both appear in expressions), then bodies, each joint
  // kind (its kSubject), drivers, forces.
  void claimName(const std::string& kind, const std::string& name);
  static void assignRows(Model& m);  // each element's constraint rows, stored once
  static void carryOnGround(Model& m);   // ground carries the points its joints and springs use
  static void checkConnected(const Model& m);  // every moving body joined, every output on one
  static void attachPoints(Model& m);    // the (body, point) pairs the elements read
  static void centreFrames(Model& m);    // dynamic analysis: frames at the centres of mass
  Model m_;
  std::map<std::string, std::unordered_set<std::string>> names_;  // hashed: 100,000 points parse in linear time
};

}  // namespace mechsynth::multibody
