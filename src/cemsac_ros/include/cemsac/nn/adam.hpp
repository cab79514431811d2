// Adam over one flat parameter buffer, with PyTorch's defaults and update formula
// (torch.optim.Adam, no weight decay, no amsgrad), step by step:
//   t += 1;  m = beta1 m + (1 - beta1) g;  v = beta2 v + (1 - beta2) g^2
//   p -= (lr / (1 - beta1^t)) * m / (sqrt(v) / sqrt(1 - beta2^t) + eps)
// The bias corrections are computed in double, the elementwise update in S.
//
// The step is split in two for threads: beginStep() once (advances t, computes the
// coefficients), then applyRange() on disjoint ranges, possibly from several threads. applyRange
// sums several gradient buffers (one per thread, in a fixed order, so results are deterministic)
// while it updates, which fuses the gradient reduction into the optimiser's single pass;
// applyRangeWithPolyak() fuses a target network's Polyak average into the same pass.
//
// Float runs an AVX-512 build of the pass where the CPU has AVX-512F, a generic build otherwise;
// both give the same bits (no fused multiply-add, IEEE sqrt and division), so a run's results do
// not depend on which CPU it ran on. vectorised = false forces the generic build (tests).
#pragma once

#include <cstddef>
#include <cstdint>
#include <istream>
#include <ostream>
#include <string>
#include <vector>

namespace cemsac::nn {

struct AdamConfig {
  double lr = 1e-3;      // learning rate, > 0
  double beta1 = 0.9;    // first-moment decay, in [0, 1)
  double beta2 = 0.999;  // second-moment decay, in [0, 1)
  double eps = 1e-8;     // denominator floor, > 0
  // Throws std::invalid_argument naming "<owner>.<field>", the value and the allowed range.
  void validate(const std::string& owner = "adam") const;
};

template <class S>
class AdamT {
 public:
  AdamT(size_t n, const AdamConfig& config);

  size_t size() const { return m_.size(); }
  const AdamConfig& config() const { return config_; }
  void setLearningRate(double lr);
  int64_t stepCount() const { return t_; }
  const S* firstMoment() const { return m_.data(); }
  const S* secondMoment() const { return v_.data(); }

  // One whole step: p -= update(g).
  void step(S* params, const S* grad);

  // Split form (see the header comment): beginStep(), then applyRange() over [begin, end) with
  // g = grads[0] + grads[1] + ... (num_grads >= 1 buffers of size()).
  void beginStep();
  void applyRange(S* params, const S* const* grads, int num_grads, size_t begin, size_t end, bool vectorised = true);
  // applyRange(), then target = (1 - tau) target + tau params on the same range, in one pass
  // (polyakUpdate()'s formula, on the stepped parameters).
  void applyRangeWithPolyak(S* params, const S* const* grads, int num_grads, size_t begin, size_t end, S* target,
                            double tau, bool vectorised = true);

  // Zero moments and step count: a fresh optimiser (CEM-SAC/CEM-TD3 give each actor one).
  void reset();

  void save(std::ostream& os) const;
  // Throws std::runtime_error on a wrong header or size.
  void load(std::istream& is);

 private:
  void pass(S* params, const S* const* grads, int num_grads, size_t begin, size_t end, S* target, double tau,
            bool vectorised);

  AdamConfig config_;
  std::vector<S> m_, v_;
  int64_t t_ = 0;
  S step_size_ = 0, bc2_sqrt_ = 1, beta1_ = 0, one_minus_beta1_ = 0, beta2_ = 0, one_minus_beta2_ = 0, eps_ = 0;
};

using Adam = AdamT<float>;

}  // namespace cemsac::nn
