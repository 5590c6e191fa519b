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
  JointKinds::forEach([&](auto kind) {
    using K = typename decltype(kind)::type;
    auto& elements = std::get<std::vector<typename ElementOf<K>::type>>(elements_);
    const auto& joints = model.joints<K>();
    for (size_t k = 0; k < joints.size(); ++k) {
      const Index<K> index(static_cast<int>(k));
      elements.emplace_back(model, joints[k], index.value, model.jointRow(index));
    }
  });
  auto& angle = std::get<std::vector<AngleDriverConstraint>>(elements_);
  auto& linear = std::get<std::vector<LinearDriverConstraint>>(elements_);
  for (size_t k = 0; k < model.drivers().size(); ++k) {
    const auto& d = model.drivers()[k];
    const int row = model.driverRow(DriverIndex(static_cast<int>(k)));
    const bool slide = d.kind == Driver::Kind::Slide;
    driver_slot_.emplace_back(slide, static_cast<int>(slide ? linear.size() : angle.size()));
    if (slide) linear.emplace_back(model, d, static_cast<int>(k), row);
    else angle.emplace_back(model, d, static_cast<int>(k), row);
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
  forEachElement([&](const auto& e) { e.phiT(t, out); });
}

MECHSYNTH_FLATTEN void Constraints::addPhi_pAll(const Geometry& g, const double* q, const Frames<double>& fr, int k,
                                                double* out) const {
  forEachElement([&](const auto& e) { e.addPhi_p(g, q, fr, k, out); });
}

MECHSYNTH_FLATTEN void Constraints::sensitivityResidualAll(const Geometry& g, const double* q,
                                                           const Frames<double>& fr, int ns, const double* dq,
                                                           double* out) const {
  forEachElement([&](const auto& e) { e.sensitivityResidual(g, q, fr, ns, dq, out); });
}

void Constraints::addPhiqV_pAll(const Geometry& g, const double* q, const Frames<double>& fr, const double* v, int k,
                                double* out) const {
  forEachElement([&](const auto& e) { e.addPhiqV_p(g, q, fr, v, k, out); });
}

void Constraints::addPhiqTL_p(const Geometry& g, const double* q, const Frames<double>& fr, const double* lambda,
                              int k, double* out) const {
  lambda = spread(lambda);
  forEachElement([&](const auto& e) { e.addPhiqTL_p(g, q, fr, lambda, k, out); });
}

}  // namespace mechsynth::multibody
