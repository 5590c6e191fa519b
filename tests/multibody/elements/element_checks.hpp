// What the element tests share: central differences, random states and the
// models they are checked on (the random linkage families, and models with
// springs, torques and time-varying drivers written here).
#pragma once

#include <doctest/doctest.h>

#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mechsynth/multibody/elements/body_frames.hpp"
#include "mechsynth/multibody/model/geometry.hpp"
#include "mechsynth/multibody/format/linkage_format.hpp"
#include "multibody/random_linkages.hpp"

namespace mechsynth::test {

/// d f / d x by central differences, f: R^n -> R^m; step h.
template <class F>
Eigen::MatrixXd centralJacobian(F&& f, const Eigen::VectorXd& x, Eigen::Index m, double h) {
  Eigen::MatrixXd J(m, x.size());
  for (Eigen::Index k = 0; k < x.size(); ++k) {
    Eigen::VectorXd a = x, b = x;
    a(k) += h, b(k) -= h;
    J.col(k) = (f(a) - f(b)) / (2.0 * h);
  }
  return J;
}

/// max |A - B| over the largest |B| (1 when B is zero): a relative error.
inline double relativeError(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  const double scale = std::max(B.cwiseAbs().maxCoeff(), 1.0);
  return (A - B).cwiseAbs().maxCoeff() / scale;
}

inline multibody::Frames<double> framesOf(const Eigen::VectorXd& q) {
  multibody::Frames<double> f(static_cast<size_t>(q.size() / 3));
  for (Eigen::Index b = 0; b < q.size() / 3; ++b) f[static_cast<size_t>(b)] = {std::cos(q(3 * b + 2)), std::sin(q(3 * b + 2))};
  return f;
}

/// Random body coordinates (not assembled: every element identity holds at
/// any q) of the model's size, and random rates.
inline Eigen::VectorXd randomState(const multibody::Model& m, std::mt19937_64& rng, double scale) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd q(m.nq());
  for (Eigen::Index k = 0; k < q.size(); ++k) q(k) = (k % 3 == 2 ? 3.0 : scale) * u(rng);
  return q;
}

inline Eigen::VectorXd randomVector(Eigen::Index n, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd v(n);
  for (auto& x : v) x = u(rng);
  return v;
}

/// The element's batched sensitivity residual (row-major, all parameters at
/// once) against Phi_q dq + Phi_p for a random dq, on the element's rows.
template <class E>
double batchedResidualError(const multibody::Geometry& geo, const E& e, const Eigen::VectorXd& q,
                            const multibody::Frames<double>& fr, const Eigen::MatrixXd& Phi_q,
                            const Eigen::MatrixXd& Phi_p) {
  const Eigen::Index nq = Phi_q.cols(), nc = Phi_q.rows(), np = Phi_p.cols();
  const Eigen::MatrixXd dq = Eigen::MatrixXd::Random(nq, np);
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const RowMajor dqr = dq;
  RowMajor res = RowMajor::Zero(nc, np);
  e.sensitivityResidual(geo, q.data(), fr, static_cast<int>(np), dqr.data(), res.data());
  const Eigen::MatrixXd expect = Phi_q * dq + Phi_p;
  int rows = 0;
  if constexpr (requires { e.rows(); }) rows = e.rows();
  else rows = E::kRows;
  double worst = 0.0;
  for (int r = e.row; r < e.row + rows; ++r) worst = std::max(worst, relativeError(res.row(r), expect.row(r)));
  return worst;
}

/// The worst relative error of an element's blocks at a random (q, v,
/// lambda) and time t against central differences: Phi_q, (Phi_q v)_q,
/// Phi_t, gamma, (Phi_q^T lambda)_q, the parameter derivatives through the
/// geometry and the batched sensitivity residual.
template <class E>
double elementWorstError(const multibody::Model& m, const E& e, std::mt19937_64& rng, double t) {
  using namespace multibody;
  const int nq = m.nq(), nc = m.nc(), np = m.np();
  std::vector<int> all(static_cast<size_t>(np));
  for (int k = 0; k < np; ++k) all[static_cast<size_t>(k)] = k;
  const std::vector<double> p = m.nominal();
  const Eigen::VectorXd p0 = Eigen::Map<const Eigen::VectorXd>(p.data(), np);
  const Geometry geo = computeGeometry(m, p, all);
  const Eigen::VectorXd q = randomState(m, rng, m.lengthScale()), v = randomVector(nq, rng),
                        lambda = randomVector(nc, rng);
  const Frames<double> fr = framesOf(q);
  auto phiAt = [&](const GeometryT<double>& g, const Eigen::VectorXd& qq) {
    Eigen::VectorXd out = Eigen::VectorXd::Zero(nc);
    e.phi(g, qq.data(), framesOf(qq), t, out.data());
    return out;
  };
  auto phiQ = [&](const GeometryT<double>& g, const Eigen::VectorXd& qq) {
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(nc, nq);
    e.forEachPhiq(g, qq.data(), framesOf(qq), [&](int r, int c, double x) { J(r, c) += x; });
    return J;
  };
  auto geometryAt = [&](const Eigen::VectorXd& pp) {
    return computeGeometry(m, std::vector<double>(pp.data(), pp.data() + np), {}).value;
  };
  const double hq = 1e-6, hp = 1e-6 * m.lengthScale();
  double worst = 0.0;
  const Eigen::MatrixXd Phi_q = phiQ(geo.value, q);
  worst = std::max(worst, relativeError(Phi_q, centralJacobian([&](const Eigen::VectorXd& x) {
                                                return phiAt(geo.value, x);
                                              }, q, nc, hq)));
  Eigen::MatrixXd PhiqV_q = Eigen::MatrixXd::Zero(nc, nq);
  e.forEachPhiqV_q(geo.value, q.data(), fr, v.data(), [&](int r, int c, double x) { PhiqV_q(r, c) += x; });
  const Eigen::MatrixXd fdV = centralJacobian(
      [&](const Eigen::VectorXd& x) { return Eigen::VectorXd(phiQ(geo.value, x) * v); }, q, nc, hq);
  worst = std::max(worst, relativeError(PhiqV_q, fdV));
  // gamma = -(Phi_q v)_q v - Phi_tt, and Phi_t, both against differences in t
  const double ht = 1e-4;
  auto phiAtT = [&](double tt) {
    Eigen::VectorXd out = Eigen::VectorXd::Zero(nc);
    e.phi(geo.value, q.data(), fr, tt, out.data());
    return out;
  };
  auto phiTAt = [&](double tt) {
    Eigen::VectorXd out = Eigen::VectorXd::Zero(nc);
    e.phiT(tt, out.data());
    return out;
  };
  worst = std::max(worst, relativeError(phiTAt(t), (phiAtT(t + ht) - phiAtT(t - ht)) / (2 * ht)));
  const Eigen::VectorXd phiTT = (phiTAt(t + ht) - phiTAt(t - ht)) / (2 * ht);
  Eigen::VectorXd gamma = Eigen::VectorXd::Zero(nc);
  e.gamma(geo.value, q.data(), fr, v.data(), t, gamma.data());
  worst = std::max(worst, relativeError(gamma, -fdV * v - phiTT));
  Eigen::MatrixXd PhiqTL_q = Eigen::MatrixXd::Zero(nq, nq);
  e.forEachPhiqTL_q(geo.value, q.data(), fr, lambda.data(), [&](int r, int c, double x) { PhiqTL_q(r, c) += x; });
  worst = std::max(worst, relativeError(PhiqTL_q, centralJacobian([&](const Eigen::VectorXd& x) {
                                                return Eigen::VectorXd(phiQ(geo.value, x).transpose() * lambda);
                                              }, q, nq, hq)));
  Eigen::MatrixXd Phi_p = Eigen::MatrixXd::Zero(nc, np), PhiqV_p = Phi_p, PhiqTL_p = Eigen::MatrixXd::Zero(nq, np);
  for (int j = 0; j < np; ++j) {
    e.addPhi_p(geo, q.data(), fr, j, Phi_p.col(j).data());
    e.addPhiqV_p(geo, q.data(), fr, v.data(), j, PhiqV_p.col(j).data());
    e.addPhiqTL_p(geo, q.data(), fr, lambda.data(), j, PhiqTL_p.col(j).data());
  }
  worst = std::max(worst, relativeError(Phi_p, centralJacobian([&](const Eigen::VectorXd& pp) {
                                                return phiAt(geometryAt(pp), q);
                                              }, p0, nc, hp)));
  worst = std::max(worst, relativeError(PhiqV_p, centralJacobian([&](const Eigen::VectorXd& pp) {
                                                return Eigen::VectorXd(phiQ(geometryAt(pp), q) * v);
                                              }, p0, nc, hp)));
  worst = std::max(worst, relativeError(PhiqTL_p, centralJacobian([&](const Eigen::VectorXd& pp) {
                                                return Eigen::VectorXd(phiQ(geometryAt(pp), q).transpose() * lambda);
                                              }, p0, nq, hp)));
  worst = std::max(worst, batchedResidualError(geo, e, q, fr, Phi_q, Phi_p));
  CHECK(Phi_q.cwiseAbs().sum() > 0.5);  // not vacuous
  return worst;
}


/// Random linkages of every family (each drawn until one builds), several seeds.
inline std::vector<multibody::Model> randomModels(int per_family, std::uint64_t seed) {
  std::vector<multibody::Model> out;
  for (const auto family : kLinkageFamilies)
    for (int k = 0, tries = 0; k < per_family && tries < 50; ++tries) {
      try {
        out.push_back(multibody::parseLinkage(randomLinkage(family, seed * 1000 + static_cast<std::uint64_t>(tries))));
        ++k;
      } catch (const std::exception&) {
      }
    }
  return out;
}

/// worstError(model, rng) below 1e-7 on three random linkages of every family for the seed.
template <class F>
void checkOnRandomModels(std::uint64_t seed, F&& worstError) {
  std::mt19937_64 rng(seed);
  const auto models = randomModels(3, seed);
  REQUIRE(models.size() >= 12);
  for (const auto& m : models) {
    CAPTURE(multibody::writeLinkage(m));
    CHECK(worstError(m, rng) < 1e-7);
  }
}

/// A two-link chain under gravity with springs (body-body and body-ground,
/// their ends, free lengths and attachments functions of parameters), a
/// damper and torques on both links; seeded positions, masses and rates.
inline multibody::Model forcedChain(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.5, 1.5);
  auto n = [&](double x) { return std::to_string(x * u(rng)); };
  const std::string text =
      "units length mm angle deg time s mass kg\n"
      "param a = " + n(300) + " in [100, 600]\n"
      "param b = " + n(200) + " in [100, 600]\n"
      "param h = " + n(40) + " in [10, 90]\n"
      "param L0 = " + n(150) + " in [50, 300]\n"
      "point O = (0, 0)\n"
      "point A = (a, " + n(50) + ")\n"
      "point B = A + polar(b, " + n(30) + ")\n"
      "point S = (a / 2, h)\n"
      "point T = (A + B) / 2 + (0, h)\n"
      "point G = (" + n(-100) + ", " + n(250) + ")\n"
      "body upper O A S  mass " + n(1) + " inertia " + n(20000) + "\n"
      "body lower A B T  mass " + n(0.8) + " inertia " + n(10000) + "\n"
      "revolute O ground upper\n"
      "revolute A upper lower\n"
      "spring inner S@upper T@lower stiffness " + n(5) + " damping " + n(0.2) + " length L0\n"
      "spring outer G@ground T@lower stiffness " + n(3) + "\n"
      "torque motor upper " + n(2000) + "\n"
      "torque brake lower " + n(-500) + "\n"
      "gravity (" + n(100) + ", -9810)\n"
      "simulate t = 0 .. 1 samples 11\n"
      "output B\n";
  return multibody::parseLinkage(text, "forced_chain");
}

}  // namespace mechsynth::test
