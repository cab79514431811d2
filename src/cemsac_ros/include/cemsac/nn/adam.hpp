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
// applyRangeWith() fuses a target network's Polyak average and the bf16 roundings of both into
// the same pass.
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

// What applyRangeWith() also does in its pass, element by element after the step (arrays indexed
// as the parameters):
//   target       target = (1 - tau) target + tau params (polyakUpdate()'s formula, on the
//                stepped parameters): a target network's Polyak average;
//   params_bf16  float only: nn::toBf16Bits of each stepped parameter, and target_bf16 (required
//                with a target) of each averaged target value: the bf16 copies a bf16 network
//                forwards with, made where the values are already in registers.
template <class S>
struct AdamAlso {
  S* target = nullptr;
  double tau = 0;
  uint16_t* params_bf16 = nullptr;
  uint16_t* target_bf16 = nullptr;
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
  // applyRange() with the work of AdamAlso in the same pass, on the same range.
  void applyRangeWith(S* params, const S* const* grads, int num_grads, size_t begin, size_t end,
                      const AdamAlso<S>& also, bool vectorised = true);

  // Zero moments and step count: a fresh optimiser (CEM-SAC/CEM-TD3 give each actor one).
  void reset();

  void save(std::ostream& os) const;
  // Throws std::runtime_error on a wrong header or size.
  void load(std::istream& is);

 private:
  AdamConfig config_;
  std::vector<S> m_, v_;
  int64_t t_ = 0;
  S step_size_ = 0, bc2_sqrt_ = 1, beta1_ = 0, one_minus_beta1_ = 0, beta2_ = 0, one_minus_beta2_ = 0, eps_ = 0;
};

using Adam = AdamT<float>;

}  // namespace cemsac::nn
