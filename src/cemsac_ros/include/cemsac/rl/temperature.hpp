// SAC's entropy temperature alpha, as two strategies behind one interface (as Tianshou):
//   kFixed  alpha stays at its initial value (paper Table II: 0.05; published code: 0.2).
//   kAuto   automatic entropy tuning: Adam (PyTorch defaults, lr alpha_lr) on log alpha
//           minimising J(log alpha) = -log alpha * (mean log pi + target_entropy), with log pi
//           detached (the actor step's sample), target entropy -|A| by default.
//           dJ/dlog alpha = -(mean log pi + target_entropy).
// log alpha is kept in double (PyTorch keeps a float32 tensor; irrelevant at these sizes).
#pragma once

#include <istream>
#include <ostream>
#include <string>

#include "cemsac/nn/adam.hpp"

namespace cemsac::rl {

enum class AlphaStrategy { kFixed, kAuto };
const char* toString(AlphaStrategy s);

class Temperature {
 public:
  Temperature(AlphaStrategy strategy, double initial_alpha, double target_entropy, double lr);

  AlphaStrategy strategy() const { return strategy_; }
  double alpha() const { return alpha_; }
  double logAlpha() const { return log_alpha_; }
  double targetEntropy() const { return target_entropy_; }

  static double loss(double log_alpha, double mean_logp, double target_entropy) {
    return -log_alpha * (mean_logp + target_entropy);
  }
  static double lossGradient(double mean_logp, double target_entropy) { return -(mean_logp + target_entropy); }

  // kAuto: one Adam step on log alpha; returns J before the step. kFixed: returns 0.
  double update(double mean_logp);

  void save(std::ostream& os) const;
  void load(std::istream& is);

 private:
  AlphaStrategy strategy_;
  double log_alpha_, alpha_, target_entropy_;
  nn::AdamT<double> adam_;
};

}  // namespace cemsac::rl
