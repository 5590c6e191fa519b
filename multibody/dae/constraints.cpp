#include "mechsynth/multibody/dae/constraints.hpp"

#include <algorithm>

namespace mechsynth::multibody {

Constraints::Constraints(const Model& model) : Constraints(model, false) {}

Constraints Constraints::allRows(const Model& model) { return Constraints(model, true); }

Constraints::Constraints(const Model& model, bool all_rows) : nq_(model.nq()), nc_(model.nc()), nc_all_(model.nc()) {
  if (!all_rows && !model.redundantRows().empty()) {
    row_.assign(static_cast<size_t>(nc_all_), 0);
    for (int r : model.redundantRows()) row_[static_cast<size_t>(r)] = -1;
    for (int r = 0; r < nc_all_; ++r)
      if (row_[static_cast<size_t>(r)] == 0) {
        row_[static_cast<size_t>(r)] = static_cast<int>(model_row_.size());
        model_row_.push_back(r);
      }
    nc_ = static_cast<int>(model_row_.size());
  }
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
  written<double>(out, false, [&](double* o) { phiTAll(t, o); });
}

void Constraints::addPhi_p(const Geometry& g, const double* q, const Frames<double>& fr, int k, double* out) const {
  written<double>(out, true, [&](double* o) { addPhi_pAll(g, q, fr, k, o); });
}

void Constraints::addPhiqV_p(const Geometry& g, const double* q, const Frames<double>& fr, const double* v, int k,
                             double* out) const {
  written<double>(out, true, [&](double* o) { addPhiqV_pAll(g, q, fr, v, k, o); });
}

void Constraints::sensitivityResidual(const Geometry& g, const double* q, const Frames<double>& fr, int ns,
                                      const double* dq, double* out) const {
  if (model_row_.empty()) return sensitivityResidualAll(g, q, fr, ns, dq, out);
  thread_local std::vector<double> all;
  const auto m = static_cast<size_t>(ns);
  all.assign(static_cast<size_t>(nc_all_) * m, 0.0);
  sensitivityResidualAll(g, q, fr, ns, dq, all.data());
  for (int r = 0; r < nc_; ++r)
    std::copy_n(all.data() + static_cast<size_t>(model_row_[static_cast<size_t>(r)]) * m, m, out + static_cast<size_t>(r) * m);
}

void Constraints::phiTAll(double t, double* out) const {
  for (int k = 0; k < nc_all_; ++k) out[k] = 0.0;
  for (const auto& d : drv_) d.phiT(t, out);
  for (const auto& d : lin_) d.phiT(t, out);
}

MECHSYNTH_FLATTEN void Constraints::addPhi_pAll(const Geometry& g, const double* q, const Frames<double>& fr, int k,
                                                double* out) const {
  for (const auto& j : rev_) j.addPhi_p(g, fr, k, out);
  for (const auto& d : drv_) d.addPhi_p(g, k, out);
  for (const auto& j : pri_) j.addPhi_p(g, q, fr, k, out);
  for (const auto& d : lin_) d.addPhi_p(g, q, fr, k, out);
}

MECHSYNTH_FLATTEN void Constraints::sensitivityResidualAll(const Geometry& g, const double* q,
                                                           const Frames<double>& fr, int ns, const double* dq,
                                                           double* out) const {
  for (const auto& j : rev_) j.sensitivityResidual(g, fr, ns, dq, out);
  for (const auto& d : drv_) d.sensitivityResidual(g, ns, dq, out);
  for (const auto& j : pri_) j.sensitivityResidual(g, q, fr, ns, dq, out);
  for (const auto& d : lin_) d.sensitivityResidual(g, q, fr, ns, dq, out);
}

void Constraints::addPhiqV_pAll(const Geometry& g, const double* q, const Frames<double>& fr, const double* v, int k,
                                double* out) const {
  for (const auto& j : rev_) j.addPhiqV_p(g, fr, v, k, out);
  for (const auto& j : pri_) j.addPhiqV_p(g, q, fr, v, k, out);
  for (const auto& d : lin_) d.addPhiqV_p(g, q, fr, v, k, out);
}

void Constraints::addPhiqTL_p(const Geometry& g, const double* q, const Frames<double>& fr, const double* lambda,
                              int k, double* out) const {
  lambda = spread(lambda);
  for (const auto& j : rev_) j.addPhiqTL_p(g, fr, lambda, k, out);
  for (const auto& j : pri_) j.addPhiqTL_p(g, q, fr, lambda, k, out);
  for (const auto& d : lin_) d.addPhiqTL_p(g, q, fr, lambda, k, out);
}

}  // namespace mechsynth::multibody
