#include "multibody/dae/constraints.hpp"

namespace mechsynth::multibody {

Constraints::Constraints(const Model& model) : nq_(model.nq()), nc_(model.nc()) {
  for (size_t k = 0; k < model.joints().size(); ++k)
    rev_.emplace_back(model, model.joints()[k], model.jointRow(JointIndex(static_cast<int>(k))));
  for (size_t k = 0; k < model.drivers().size(); ++k)
    drv_.emplace_back(model, model.drivers()[k], static_cast<int>(k), model.driverRow(DriverIndex(static_cast<int>(k))));
}

void Constraints::phiT(double t, double* out) const {
  for (int k = 0; k < nc_; ++k) out[k] = 0.0;
  for (const auto& d : drv_) d.phiT(t, out);
}

MECHSYNTH_FLATTEN void Constraints::addPhi_p(const Geometry& g, const Frames<double>& fr, int k, double* out) const {
  for (const auto& j : rev_) j.addPhi_p(g, fr, k, out);
  for (const auto& d : drv_) d.addPhi_p(g, k, out);
}

MECHSYNTH_FLATTEN void Constraints::sensitivityResidual(const Geometry& g, const Frames<double>& fr, int ns, const double* dq,
                                      double* out) const {
  for (const auto& j : rev_) j.sensitivityResidual(g, fr, ns, dq, out);
  for (const auto& d : drv_) d.sensitivityResidual(g, ns, dq, out);
}

void Constraints::addPhiqV_p(const Geometry& g, const Frames<double>& fr, const double* v, int k, double* out) const {
  for (const auto& j : rev_) j.addPhiqV_p(g, fr, v, k, out);
}

void Constraints::addPhiqTL_p(const Geometry& g, const Frames<double>& fr, const double* lambda, int k,
                              double* out) const {
  for (const auto& j : rev_) j.addPhiqTL_p(g, fr, lambda, k, out);
}

}  // namespace mechsynth::multibody
