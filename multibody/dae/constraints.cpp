#include "multibody/dae/constraints.hpp"

namespace mechsynth::multibody {

Constraints::Constraints(const Model& model) : nq_(model.nq()), nc_(model.nc()) {
  for (size_t k = 0; k < model.joints().size(); ++k)
    rev_.emplace_back(model, model.joints()[k], model.jointRow(JointIndex(static_cast<int>(k))));
  for (size_t k = 0; k < model.prismatics().size(); ++k)
    pri_.emplace_back(model, model.prismatics()[k], static_cast<int>(k),
                      model.prismaticRow(PrismaticIndex(static_cast<int>(k))));
  for (size_t k = 0; k < model.drivers().size(); ++k) {
    const auto& d = model.drivers()[k];
    const int row = model.driverRow(DriverIndex(static_cast<int>(k)));
    if (d.kind == Driver::Kind::Slide) {
      driver_slot_.emplace_back(true, static_cast<int>(lin_.size()));
      lin_.emplace_back(model, d, row);
    } else {
      driver_slot_.emplace_back(false, static_cast<int>(drv_.size()));
      drv_.emplace_back(model, d, static_cast<int>(k), row);
    }
  }
}

void Constraints::phiT(double t, double* out) const {
  for (int k = 0; k < nc_; ++k) out[k] = 0.0;
  for (const auto& d : drv_) d.phiT(t, out);
  for (const auto& d : lin_) d.phiT(t, out);
}

MECHSYNTH_FLATTEN void Constraints::addPhi_p(const Geometry& g, const double* q, const Frames<double>& fr, int k,
                                             double* out) const {
  for (const auto& j : rev_) j.addPhi_p(g, fr, k, out);
  for (const auto& d : drv_) d.addPhi_p(g, k, out);
  for (const auto& j : pri_) j.addPhi_p(g, q, fr, k, out);
  for (const auto& d : lin_) d.addPhi_p(g, q, fr, k, out);
}

MECHSYNTH_FLATTEN void Constraints::sensitivityResidual(const Geometry& g, const double* q, const Frames<double>& fr,
                                                        int ns, const double* dq, double* out) const {
  for (const auto& j : rev_) j.sensitivityResidual(g, fr, ns, dq, out);
  for (const auto& d : drv_) d.sensitivityResidual(g, ns, dq, out);
  for (const auto& j : pri_) j.sensitivityResidual(g, q, fr, ns, dq, out);
  for (const auto& d : lin_) d.sensitivityResidual(g, q, fr, ns, dq, out);
}

void Constraints::addPhiqV_p(const Geometry& g, const double* q, const Frames<double>& fr, const double* v, int k,
                             double* out) const {
  for (const auto& j : rev_) j.addPhiqV_p(g, fr, v, k, out);
  for (const auto& j : pri_) j.addPhiqV_p(g, q, fr, v, k, out);
  for (const auto& d : lin_) d.addPhiqV_p(g, q, fr, v, k, out);
}

void Constraints::addPhiqTL_p(const Geometry& g, const double* q, const Frames<double>& fr, const double* lambda,
                              int k, double* out) const {
  for (const auto& j : rev_) j.addPhiqTL_p(g, fr, lambda, k, out);
  for (const auto& j : pri_) j.addPhiqTL_p(g, q, fr, lambda, k, out);
  for (const auto& d : lin_) d.addPhiqTL_p(g, q, fr, lambda, k, out);
}

}  // namespace mechsynth::multibody
