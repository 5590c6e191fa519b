#include "mechsynth/multibody/dae/prescribed.hpp"

#include <cmath>
#include <tuple>

namespace mechsynth::multibody {

PrescribedMotion::PrescribedMotion(const Constraints& c) : c_(&c) {
  const auto& revs = c.revolutes();
  const auto& drvs = c.drivers();
  const int nb = c.nq() / 3;
  std::vector<bool> prescribed(static_cast<size_t>(nb), false), rev_used(revs.size(), false),
      drv_used(drvs.size(), false);
  auto known = [&](int b) { return b < 0 || prescribed[static_cast<size_t>(b)]; };
  for (bool found = true; found;) {  // parents before children
    found = false;
    for (size_t d = 0; d < drvs.size(); ++d) {
      if (drv_used[d]) continue;
      const int bi = drvs[d].bi, bj = drvs[d].bj;
      // The driver sets phi_bj - phi_bi: either body may be the one it moves.
      for (const auto& [child, parent, sign] : {std::tuple{bj, bi, 1.0}, std::tuple{bi, bj, -1.0}}) {
        if (child < 0 || child == parent || known(child) || !known(parent)) continue;
        for (size_t r = 0; r < revs.size(); ++r) {
          const auto& j = revs[r];
          const bool forward = j.bi == child && j.bj == parent, backward = j.bj == child && j.bi == parent;
          if (rev_used[r] || !(forward || backward)) continue;
          links_.push_back({child, parent, forward ? j.ai : j.aj, forward ? j.aj : j.ai, static_cast<int>(d), sign});
          prescribed[static_cast<size_t>(child)] = rev_used[r] = drv_used[d] = found = true;
          break;
        }
        if (drv_used[d]) break;
      }
    }
  }
  reduced_coordinate_.assign(static_cast<size_t>(c.nq()), -1);
  for (int b = 0; b < nb; ++b)
    if (!prescribed[static_cast<size_t>(b)])
      for (int k = 0; k < 3; ++k) {
        reduced_coordinate_[static_cast<size_t>(3 * b + k)] = static_cast<int>(free_coordinates_.size());
        free_coordinates_.push_back(3 * b + k);
      }
  // the rows the explicit motion satisfies by construction
  std::vector<bool> held(static_cast<size_t>(c.modelRows()), false);  // the elements' rows are the model's
  for (size_t r = 0; r < revs.size(); ++r)
    for (int k = 0; k < RevoluteConstraint::kRows; ++k) held[static_cast<size_t>(revs[r].row + k)] = rev_used[r];
  for (size_t d = 0; d < drvs.size(); ++d) held[static_cast<size_t>(drvs[d].row)] = drv_used[d];
  reduced_row_.assign(static_cast<size_t>(c.nc()), -1);
  for (int r = 0; r < c.nc(); ++r) {
    if (held[static_cast<size_t>(c.modelRow(r))]) continue;
    reduced_row_[static_cast<size_t>(r)] = static_cast<int>(kept_rows_.size());
    kept_rows_.push_back(r);
  }
  // Nothing left to integrate (or a model that is not square): keep every body.
  if (free_coordinates_.empty() || kept_rows_.size() != free_coordinates_.size()) *this = PrescribedMotion();
}

namespace {
Vec2<double> rotated(double c, double s, const Vec2<double>& v) { return {c * v.x() - s * v.y(), s * v.x() + c * v.y()}; }
}  // namespace

void PrescribedMotion::positions(const GeometryT<double>& g, double t, double* q, double* qdot,
                                 Frames<double>& fr) const {
  const auto& drvs = c_->drivers();
  for (const auto& l : links_) {  // a parent's rotation is in fr before its child's
    const double* qp = l.parent >= 0 ? q + 3 * l.parent : nullptr;
    const double phi_p = qp ? qp[2] : 0.0;
    const double phi = phi_p + l.sign * drvs[static_cast<size_t>(l.driver)].angle(g, t);
    const Vec2<double> rp = qp ? fr[static_cast<size_t>(l.parent)] : Vec2<double>(1.0, 0.0);
    Vec2<double>& rc = fr[static_cast<size_t>(l.child)];
    rc = Vec2<double>(std::cos(phi), std::sin(phi));
    const Vec2<double> ap = rotated(rp.x(), rp.y(), g.s[static_cast<size_t>(l.a_parent)]);
    const Vec2<double> ac = rotated(rc.x(), rc.y(), g.s[static_cast<size_t>(l.a_child)]);
    double* qc = q + 3 * l.child;
    qc[0] = (qp ? qp[0] : 0.0) + ap.x() - ac.x();
    qc[1] = (qp ? qp[1] : 0.0) + ap.y() - ac.y();
    qc[2] = phi;
    if (!qdot) continue;
    const double* vp = l.parent >= 0 ? qdot + 3 * l.parent : nullptr;
    const double w_p = vp ? vp[2] : 0.0;
    const double w = w_p + l.sign * drvs[static_cast<size_t>(l.driver)].law.derivative(1, t);
    double* vc = qdot + 3 * l.child;
    vc[0] = (vp ? vp[0] : 0.0) - ap.y() * w_p + ac.y() * w;
    vc[1] = (vp ? vp[1] : 0.0) + ap.x() * w_p - ac.x() * w;
    vc[2] = w;
  }
}

void PrescribedMotion::sensitivity(const Geometry& g, const Frames<double>& fr, int k, double* dq) const {
  const auto& s = g.value.s;
  auto ds = [&](int a) { return Vec2<double>(g.s_p(2 * a, k), g.s_p(2 * a + 1, k)); };
  for (const auto& l : links_) {
    const double* dp = l.parent >= 0 ? dq + 3 * l.parent : nullptr;
    Vec2<double> ap = s[static_cast<size_t>(l.a_parent)], dap = ds(l.a_parent);
    if (dp) {
      const auto& f = fr[static_cast<size_t>(l.parent)];
      ap = rotated(f.x(), f.y(), ap), dap = rotated(f.x(), f.y(), dap);
    }
    const auto& f = fr[static_cast<size_t>(l.child)];
    const Vec2<double> ac = rotated(f.x(), f.y(), s[static_cast<size_t>(l.a_child)]);
    const Vec2<double> dac = rotated(f.x(), f.y(), ds(l.a_child));
    const double dphi_p = dp ? dp[2] : 0.0;
    const double dphi = dphi_p + l.sign * g.offset_p(l.driver, k);
    // d(r_p + A_p s_p - A_c s_c) = dr_p + perp(a_p) dphi_p + A_p ds_p - perp(a_c) dphi - A_c ds_c
    const Vec2<double> dr = (dp ? Vec2<double>(dp[0], dp[1]) : Vec2<double>(0.0, 0.0)) + perp(ap) * dphi_p + dap -
                            perp(ac) * dphi - dac;
    double* dc = dq + 3 * l.child;
    dc[0] = dr.x();
    dc[1] = dr.y();
    dc[2] = dphi;
  }
}

}  // namespace mechsynth::multibody
