// Adam (Kingma & Ba) with Keras' defaults, or plain SGD (with optional
// momentum, m = momentum m + g, w -= lr m). The state is kept per weight
// array, and the step counter advances once per step (not once per array:
// Adam's bias correction must see the true step number).
#pragma once

#include <cmath>
#include <string>

#include "mechsynth/common/errors.hpp"
#include <cmath>
#include <vector>

#include "mechsynth/surrogate/layer.hpp"

namespace mechsynth::surrogate {

struct AdamOptions {
  double learning_rate = 1e-3, beta1 = 0.9, beta2 = 0.999, epsilon = 1e-7;
  double clip_norm = 0.0;  ///< > 0: scale the whole gradient to at most this norm
  bool sgd = false;        ///< plain SGD instead of Adam (beta and epsilon unused)
  double momentum = 0.0;   ///< SGD only
  /// Whether the options make sense (a positive finite learning rate, betas in [0, 1), ...); why not in *why.
  bool isValid(std::string* why) const {
    auto ok = [](double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v < hi; };
    if (!(ok(learning_rate, 0, HUGE_VAL) && learning_rate > 0)) return common::invalid(why, "the learning rate must be positive");
    if (!ok(beta1, 0, 1) || !ok(beta2, 0, 1)) return common::invalid(why, "Adam's betas must lie in [0, 1)");
    if (!(ok(epsilon, 0, HUGE_VAL) && epsilon > 0)) return common::invalid(why, "Adam's epsilon must be positive");
    if (!ok(clip_norm, 0, HUGE_VAL)) return common::invalid(why, "the clip norm must not be negative (0: off)");
    if (!(momentum >= 0 && momentum <= 1)) return common::invalid(why, "the momentum must lie in [0, 1]");
    return true;
  }
};

template <class S>
class Adam {
 public:
  explicit Adam(AdamOptions o = {}) : o_(o) {}

  /// One step: w -= lr * mhat / (sqrt(vhat) + eps) for every array.
  void step(const std::vector<Seq<S>*>& weights, const std::vector<const Seq<S>*>& grads) {
    if (m_.empty())
      for (const auto* w : weights) m_.push_back(Seq<S>::Zero(w->rows(), w->cols())), v_.push_back(m_.back());
    ++t_;
    double scale = 1.0;
    if (o_.clip_norm > 0) {
      double n2 = 0;
      for (const auto* g : grads) n2 += static_cast<double>(g->squaredNorm());
      if (std::sqrt(n2) > o_.clip_norm) scale = o_.clip_norm / std::sqrt(n2);
    }
    const double c1 = 1 - std::pow(o_.beta1, static_cast<double>(t_)), c2 = 1 - std::pow(o_.beta2, static_cast<double>(t_));
    const auto b1 = static_cast<S>(o_.beta1), b2 = static_cast<S>(o_.beta2);
    for (size_t k = 0; k < weights.size(); ++k) {
      const auto g = (grads[k]->array() * static_cast<S>(scale)).eval();
      if (o_.sgd) {
        m_[k].array() = static_cast<S>(o_.momentum) * m_[k].array() + g;
        weights[k]->array() -= static_cast<S>(o_.learning_rate) * m_[k].array();
        continue;
      }
      m_[k].array() = b1 * m_[k].array() + (S(1) - b1) * g;
      v_[k].array() = b2 * v_[k].array() + (S(1) - b2) * g.square();
      weights[k]->array() -= static_cast<S>(o_.learning_rate) * (m_[k].array() / static_cast<S>(c1)) /
                             ((v_[k].array() / static_cast<S>(c2)).sqrt() + static_cast<S>(o_.epsilon));
    }
  }
  long steps() const { return t_; }
  void setLearningRate(double lr) { o_.learning_rate = lr; }
  /// The state, for checkpoints.
  std::vector<Seq<S>>& moments1() { return m_; }
  std::vector<Seq<S>>& moments2() { return v_; }
  const std::vector<Seq<S>>& moments1() const { return m_; }
  const std::vector<Seq<S>>& moments2() const { return v_; }
  void setSteps(long t) { t_ = t; }

 private:
  AdamOptions o_;
  std::vector<Seq<S>> m_, v_;
  long t_ = 0;
};

// Compiled once, in instantiations.cpp, for the two scalars in use.
extern template class Adam<float>;
extern template class Adam<double>;

}  // namespace mechsynth::surrogate
