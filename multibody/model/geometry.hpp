// Geometry: everything the equations need from the parameters p, evaluated
// once per run — each point's coordinates in each body frame that carries
// it, the drivers' initial angles, the springs' free lengths and the initial
// body coordinates q0. Evaluated in dual numbers it also gives their exact
// derivatives with respect to the chosen parameters.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "mechsynth/multibody/model/model.hpp"

namespace mechsynth::multibody {

template <class S>
using Vec2 = Eigen::Matrix<S, 2, 1>;

template <class S>
struct GeometryT {
  std::vector<Vec2<S>> s;         ///< (attachments) point in body frame [length]
  std::vector<S> driver_offset;   ///< (drivers) driven angle at t = 0 [rad]
  std::vector<S> free_length;     ///< (springs) [length]
  std::vector<Vec2<S>> axis;      ///< (prismatic joints) unit axis in the guide's frame
  std::vector<S> slide_angle;     ///< (prismatic joints) slider's angle minus the guide's at t = 0 [rad]
  Eigen::Matrix<S, Eigen::Dynamic, 1> q0;  ///< (nq) body coordinates at t = 0 [length, rad]
  std::vector<S> physical;        ///< the physical values, at Model::physicalLayout()'s places
  Eigen::Matrix<S, Eigen::Dynamic, 1> mass;  ///< (nq) diagonal of the mass matrix: m, m, J per body
  std::string degenerate;         ///< non-empty: why the geometry cannot be used
  std::string degenerate_subject; ///< "body:name" of the degenerate body
};

template <class S>
GeometryT<S> evaluateGeometry(const Model& model, std::span<const S> p);

/// Geometry values and, for `sens` parameters, their derivatives.
struct Geometry {
  GeometryT<double> value;
  std::vector<int> sens;       ///< parameter indices the derivatives are taken for
  Eigen::MatrixXd s_p;         ///< (2 attachments x ns)
  Eigen::MatrixXd offset_p;    ///< (drivers x ns)
  Eigen::MatrixXd length_p;    ///< (springs x ns)
  Eigen::MatrixXd axis_p;      ///< (2 prismatic joints x ns)
  Eigen::MatrixXd slide_angle_p;  ///< (prismatic joints x ns)
  Eigen::MatrixXd q0_p;        ///< (nq x ns)
  Eigen::MatrixXd physical_p;  ///< (physical values x ns)
  Eigen::MatrixXd mass_p;      ///< (nq x ns)
  int ns() const { return static_cast<int>(sens.size()); }
};

/// Geometry at p; derivatives only when `sens` is not empty.
Geometry computeGeometry(const Model& model, std::span<const double> p, const std::vector<int>& sens);

/// The geometry as dual numbers whose gradients are g's derivatives (ns
/// each): what a directional derivative through an element's templated
/// functions needs when no closed form is written.
GeometryT<Dual> dualGeometry(const Geometry& g);

/// p as dual numbers seeded for the `sens` parameters.
std::vector<Dual> seedDuals(std::span<const double> p, const std::vector<int>& sens);

}  // namespace mechsynth::multibody
