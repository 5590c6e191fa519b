#include "mechsynth/multibody/integrator/output_sampler.hpp"

#include <algorithm>

#include "mechsynth/multibody/integrator/sample_batch.hpp"

namespace mechsynth::multibody {

OutputSampler::OutputSampler(const Model& model, const Equations& eq, EquationsData& data, const SimulatorOptions& opt,
                             const std::vector<int>& sens, const std::vector<double>& times)
    : eq_(eq), data_(data), opt_(opt), sens_(sens), times_(times) {
  for (auto p : model.outputs()) {
    for (size_t b = 1; b < model.bodies().size(); ++b) {
      const int a = model.attachment(BodyIndex(static_cast<int>(b)), p);
      if (a >= 0) {
        output_attachment_.emplace_back(static_cast<int>(b) - 1, a);
        break;
      }
    }
  }
  const auto n = static_cast<Eigen::Index>(eq.size());
  Dn_.resize(n, StepHistory::kMaxOrder + 1);
  ys_.resize(n);
  yds_.resize(n);
  ss_.assign(sens.size(), Eigen::VectorXd::Zero(n));
  for (auto* M : {&S0_, &Sd0_, &S1_, &Sd1_}) M->setZero(n, static_cast<Eigen::Index>(sens.size()));
  outputs_only_ = !opt.record_bodies && eq.analysis() == Analysis::Kinematic;
  // Where each output body's coordinates are in y (-1: a prescribed body's).
  const PrescribedMotion& pm = eq.prescribed();
  for (const auto& [b, a] : output_attachment_)
    output_row_.push_back(pm.empty() ? 3 * b : pm.reducedCoordinate()[static_cast<size_t>(3 * b)]);
  samples_in_full_ = !pm.empty() && (!outputs_only_ || opt.body_sensitivities ||
                                     std::find(output_row_.begin(), output_row_.end(), -1) != output_row_.end());
  if (samples_in_full_) {
    q_full_.resize(eq.nq()), qdot_full_.resize(eq.nq());
    s_full_.assign(sens.size(), Eigen::VectorXd::Zero(eq.nq()));
  }
  std::vector<int> output_rows;  // the rows of y that the output points need
  for (const int o : output_row_)
    for (int c = 0; o >= 0 && c < 3; ++c)
      if (std::find(output_rows.begin(), output_rows.end(), o + c) == output_rows.end()) output_rows.push_back(o + c);
  const int body_rows = std::min(eq.nq(), static_cast<int>(n));  // q in y: all of y for kinematic analysis
  for (int r = 0; r < static_cast<int>(n); ++r) interp_rows_.push_back(r);
  if (outputs_only_ && !samples_in_full_) interp_rows_ = output_rows;
  for (int r = 0; r < body_rows; ++r) sens_rows_.push_back(r);
  if (!opt.body_sensitivities && !samples_in_full_) sens_rows_ = output_rows;
  batch_outputs_ = outputs_only_ && !samples_in_full_;
  sens_slot_.assign(static_cast<size_t>(n), -1);
  for (size_t i = 0; i < sens_rows_.size(); ++i) sens_slot_[static_cast<size_t>(sens_rows_[i])] = static_cast<int>(i);
  s_ptr_.resize(sens.size());
  for (size_t k = 0; k < sens.size(); ++k) s_ptr_[k] = ss_[k].data();
}

void OutputSampler::start(const Geometry& geo, double t0, const std::vector<Eigen::VectorXd>& s0,
                          const std::vector<Eigen::VectorXd>& sp0) {
  geo_ = &geo;
  // the batch buffers follow the output instants (Simulator::setOutputTimes may change their number)
  if (b_dt_.size() != times_.size())
    for (auto* v : {&b_dt_, &b_u_, &b_c_, &b_s_, &b_ax_, &b_ay_, &b_y_[0], &b_y_[1], &b_y_[2]}) v->assign(times_.size(), 0.0);
  output_rotation_.assign(output_attachment_.size(), RotationNear());  // nothing from the run before
  for (size_t k = 0; k < sens_.size(); ++k) {
    S1_.col(static_cast<Eigen::Index>(k)) = s0[k];
    Sd1_.col(static_cast<Eigen::Index>(k)) = sp0[k];
  }
  ts1_ = t0;
}

void OutputSampler::sensitivityEnd(double tn, const double* const* s_n, const double* const* s_pred,
                                   const double* const* sp_pred, double cj) {
  std::swap(S0_, S1_);
  std::swap(Sd0_, Sd1_);
  ts0_ = ts1_;
  ts1_ = tn;
  const auto n = static_cast<Eigen::Index>(eq_.size());
  for (size_t i = 0; i < sens_.size(); ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    using Map = Eigen::Map<const Eigen::VectorXd>;
    const Map s(s_n[i], n), s0(s_pred[i], n);
    S1_.col(k) = s;
    Sd1_.col(k) = Map(sp_pred[i], n) + cj * (s - s0);
  }
}

void OutputSampler::loadStep(double tn, int order, const StepHistory& history) {
  interp_order_ = order;
  interp_tn_ = tn;
  history.newton(interp_order_, interp_rows_, Dn_, interp_z_);
  if (sens_.empty()) return;
  // the Hermite cubic of each needed component as a polynomial in u
  const double h = ts1_ - ts0_;
  const size_t nr = sens_rows_.size();
  sens_poly_.resize(sens_.size() * nr * 4);
  double* c = sens_poly_.data();
  for (size_t i = 0; i < sens_.size(); ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    for (const int r : sens_rows_) {
      const double s0 = S0_(r, k), d0 = h * Sd0_(r, k), s1 = S1_(r, k), d1 = h * Sd1_(r, k);
      c[0] = s0;
      c[1] = d0;
      c[2] = 3 * (s1 - s0) - 2 * d0 - d1;
      c[3] = 2 * (s0 - s1) + d0 + d1;
      c += 4;
    }
  }
}

void OutputSampler::evalSensitivities(double t) {
  const double h = ts1_ - ts0_, u = h > 0.0 ? (t - ts0_) / h : 1.0;
  const double* c = sens_poly_.data();
  for (size_t i = 0; i < sens_.size(); ++i) {
    double* out = ss_[i].data();
    for (const int r : sens_rows_) {
      out[r] = ((c[3] * u + c[2]) * u + c[1]) * u + c[0];
      c += 4;
    }
  }
}

// IDAS's y' at tn is the BDF formula's, more accurate there than this
// interpolant's derivative: rates come from here only between step ends.
void OutputSampler::evalInterpolant(double t) {
  const double dt = t - interp_tn_;
  const int ld = static_cast<int>(Dn_.rows());
  for (const int r : interp_rows_) {
    ys_(r) = StepHistory::value(&Dn_(r, 0), ld, interp_z_, interp_order_, dt);
    if (!outputs_only_) yds_(r) = StepHistory::derivative(&Dn_(r, 0), ld, interp_z_, interp_order_, dt);  // rates recorded
  }
}

void OutputSampler::recordBatch(SimulationResult& r, Eigen::Index first, int m, double tret) {
  if (m <= 0) return;
  const Geometry& geo = *geo_;
  const double* t = times_.data() + first;
  const double h = ts1_ - ts0_;
  for (int j = 0; j < m; ++j) {
    const double tj = std::min(t[j], tret);
    b_dt_[static_cast<size_t>(j)] = tj - interp_tn_;
    b_u_[static_cast<size_t>(j)] = h > 0.0 ? (tj - ts0_) / h : 1.0;
  }
  r.t.segment(first, m) = Eigen::Map<const Eigen::VectorXd>(t, m);
  const size_t nr = sens_rows_.size();
  const int ld = static_cast<int>(Dn_.rows());
  for (size_t o = 0; o < output_attachment_.size(); ++o) {
    const int a = output_attachment_[o].second, b3 = output_row_[o];
    for (int c = 0; c < 3; ++c)
      batch::newton(m, b_dt_.data(), &Dn_(b3 + c, 0), ld, interp_z_.data(), interp_order_, b_y_[c].data());
    output_rotation_[o].at(b_y_[2].data(), m, b_c_.data(), b_s_.data());
    const auto& s = geo.value.s[static_cast<size_t>(a)];
    const auto col = 2 * static_cast<Eigen::Index>(o);
    batch::point(m, b_y_[0].data(), b_y_[1].data(), b_c_.data(), b_s_.data(), s.x(), s.y(), b_ax_.data(), b_ay_.data(),
                 &r.points(first, col), &r.points(first, col + 1));
    for (size_t k = 0; k < sens_.size(); ++k) {
      auto poly = [&](int yrow) {
        return sens_poly_.data() + (k * nr + static_cast<size_t>(sens_slot_[static_cast<size_t>(yrow)])) * 4;
      };
      const auto kk = static_cast<Eigen::Index>(k);
      batch::pointSensitivity(m, b_u_.data(), poly(b3), poly(b3 + 1), poly(b3 + 2), b_c_.data(), b_s_.data(),
                              b_ax_.data(), b_ay_.data(), geo.s_p(2 * a, kk), geo.s_p(2 * a + 1, kk),
                              &r.dpoints[k](first, col), &r.dpoints[k](first, col + 1));
    }
  }
}

void OutputSampler::record(SimulationResult& r, Eigen::Index row, double t, const double* yv, const double* qdot,
                           const std::vector<const double*>& sv_in) {
  const Geometry& geo = *geo_;
  const int nq = eq_.nq();
  const std::vector<const double*>* sv_ptr = &sv_in;
  if (samples_in_full_) {  // all bodies' coordinates, the prescribed ones in closed form
    eq_.fullCoordinates(data_, t, yv, q_full_.data());
    if (!outputs_only_) eq_.fullRates(data_, t, yv, qdot, qdot_full_.data());
    s_full_ptr_.resize(sv_in.size());
    for (size_t k = 0; k < sv_in.size(); ++k) {
      eq_.fullSensitivity(data_, t, yv, static_cast<int>(k), sv_in[k], s_full_[k].data());
      s_full_ptr_[k] = s_full_[k].data();
    }
    yv = q_full_.data(), qdot = qdot_full_.data(), sv_ptr = &s_full_ptr_;
  }
  const auto& sv_all = *sv_ptr;
  r.t(row) = t;
  if (eq_.analysis() == Analysis::Dynamic) {
    r.q.row(row) = Eigen::Map<const Eigen::VectorXd>(yv, nq).transpose();
    r.v.row(row) = Eigen::Map<const Eigen::VectorXd>(yv + nq, nq).transpose();
    r.lambda.row(row) = Eigen::Map<const Eigen::VectorXd>(yv + 2 * nq, eq_.nc()).transpose();
  } else if (!outputs_only_) {
    r.q.row(row) = Eigen::Map<const Eigen::VectorXd>(yv, nq).transpose();
    r.v.row(row) = Eigen::Map<const Eigen::VectorXd>(qdot, nq).transpose();
  }
  for (size_t o = 0; o < output_attachment_.size(); ++o) {
    const auto [body, a] = output_attachment_[o];
    const int b3 = samples_in_full_ ? 3 * body : output_row_[o];  // the body's x, y, phi
    const auto& s = geo.value.s[static_cast<size_t>(a)];
    double c, sn;
    output_rotation_[o].at(yv[b3 + 2], c, sn);
    const double ax = c * s.x() - sn * s.y(), ay = sn * s.x() + c * s.y();
    const auto col = 2 * static_cast<Eigen::Index>(o);
    r.points(row, col) = yv[b3] + ax;
    r.points(row, col + 1) = yv[b3 + 1] + ay;
    for (size_t k = 0; k < sv_all.size(); ++k) {
      // d(r + A s)/dp = dr + perp(A s) dphi + A ds
      const double* sv = sv_all[k];
      const double dsx = geo.s_p(2 * a, static_cast<Eigen::Index>(k));
      const double dsy = geo.s_p(2 * a + 1, static_cast<Eigen::Index>(k));
      const double dphi = sv[b3 + 2];
      r.dpoints[k](row, col) = sv[b3] - ay * dphi + c * dsx - sn * dsy;
      r.dpoints[k](row, col + 1) = sv[b3 + 1] + ax * dphi + sn * dsx + c * dsy;
    }
  }
  if (opt_.body_sensitivities)
    for (size_t k = 0; k < sv_all.size(); ++k)
      r.dq[k].row(row) = Eigen::Map<const Eigen::VectorXd>(sv_all[k], nq).transpose();
}

}  // namespace mechsynth::multibody
