// Bodies whose motion the drivers prescribe outright: a body pinned by a
// revolute joint to ground (or to such a body) whose angle a driver sets
// relative to that same body, like the driven crank of a four-bar. With c
// the body, p its parent and s the joint point in each frame,
//   phi_c = phi_p + sigma (driven angle),   r_c = r_p + A_p s_p - A_c s_c,
// and the joint's and the driver's three rows of Phi hold identically.
// Ordered parents first, Phi_q is block triangular with a unit-determinant
// block for each such body, so kinematic analysis can integrate the other
// bodies alone, with the same solution and the same det Phi_q.
#pragma once

#include <vector>

#include "mechsynth/multibody/dae/constraints.hpp"

namespace mechsynth::multibody {

class PrescribedMotion {
 public:
  PrescribedMotion() = default;
  /// Finds the prescribed bodies; none if that would leave no unknown.
  explicit PrescribedMotion(const Constraints& c);

  bool empty() const { return links_.empty(); }
  int nfree() const { return static_cast<int>(free_coordinates_.size()); }
  /// Reduced unknown i is full coordinate freeCoordinates()[i].
  const std::vector<int>& freeCoordinates() const { return free_coordinates_; }
  /// Full coordinate -> reduced unknown, -1 for a prescribed body's.
  const std::vector<int>& reducedCoordinate() const { return reduced_coordinate_; }
  /// Reduced row i is full row keptRows()[i].
  const std::vector<int>& keptRows() const { return kept_rows_; }
  /// Full row -> reduced row, -1 for the rows that hold identically.
  const std::vector<int>& reducedRow() const { return reduced_row_; }

  /// The prescribed bodies' coordinates at t into q (nq), their rotations into
  /// fr (one per moving body, sized), and their rates into qdot unless it is
  /// null; the other entries are left alone.
  void positions(const GeometryT<double>& g, double t, double* q, double* qdot, Frames<double>& fr) const;
  /// d/dp_k of the prescribed bodies' coordinates into dq (nq), at q with its frames.
  void sensitivity(const Geometry& g, const Frames<double>& fr, int k, double* dq) const;

 private:
  struct Link {
    int child, parent;          // moving-body indices; parent -1 for ground
    int a_child, a_parent;      // the joint's attachments
    int driver;                 // driver index
    double sign;                // phi_c - phi_p = sign * driven angle
  };
  const Constraints* c_ = nullptr;
  std::vector<Link> links_;  // parents before children
  std::vector<int> free_coordinates_, reduced_coordinate_, kept_rows_, reduced_row_;
};

}  // namespace mechsynth::multibody
