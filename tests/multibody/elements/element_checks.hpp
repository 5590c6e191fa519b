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
