// Twin Q critics with Polyak-averaged targets, shared by SAC and TD3.
//
// Q_i(s, a) = net_i([s, a]), (obs + act) -> hidden -> 1, i = 1, 2, actions in env units. Hidden
// activation: ReLU by default (SAC, Tianshou); TD3 passes leaky ReLU (CEM-RL's critics).
// Both critics live in one flat buffer [Q1 | Q2] (likewise the targets and each thread's
// gradient), with one Adam over both: Adam is elementwise, so this equals one optimiser per
// critic (and PyTorch's single optimiser over both).
//
// Inputs are row-major (rows x (obs + act)) concatenated [s | a] buffers. Row ranges [r0, r1)
// let threads split a batch (see nn/mlp.hpp); slot s writes its parameter gradient to
// slotGrad(s) and stepRange() sums the slots in slot order (deterministic).
//
// Polyak (tau): target <- (1 - tau) * target + tau * online, elementwise in S as
// target * S(1 - tau) + S(tau) * online.
//
// bf16 (workspaces built under a bf16 GEMM config): the critics keep the bf16 rounding of their
// online and target parameters beside them, made in the optimiser's pass (Adam and Polyak round
// the values they write, nn::AdamAlso) and by every other writer here (initialize, load,
// copyOnlineToTarget, polyakRange), so each weight version is rounded once, not at each of the
// three forwards an update makes with it. The forwards take that rounding (MlpT::forward's
// `rounded`): the same bits as rounding in the layers. Only this class writes the parameters
// while it keeps the rounding; mutableParams() hands out write access and ends the keeping for
// good (the layers then round on every forward, as without it).
#pragma once

#include <istream>
#include <ostream>
#include <vector>

#include <cemsac_common/rng.hpp>

#include "cemsac/nn/adam.hpp"
#include "cemsac/nn/mlp.hpp"

namespace cemsac::rl {

template <class S>
class TwinCriticT {
 public:
  static constexpr int kMaxSlots = 8;
  // max_rows: the largest batch; slots: threads that may hold separate gradients (1..kMaxSlots).
  // gemm: the backend of both critics' workspaces (float; OpenBLAS fp32 by default).
  TwinCriticT(int obs_dim, int act_dim, const std::vector<int>& hidden, int max_rows, int slots,
              const nn::AdamConfig& adam, nn::Activation activation = nn::Activation::kRelu,
              const nn::GemmConfig& gemm = nn::GemmConfig{});

  int obsDim() const { return obs_dim_; }
  int actDim() const { return act_dim_; }
  int inputSize() const { return obs_dim_ + act_dim_; }
  int maxRows() const { return ws1_.maxRows(); }
  int slots() const { return static_cast<int>(grads_.size()); }
  const nn::MlpT<S>& net() const { return net_; }
  // One critic's parameter count; the buffers below hold 2 * paramCount().
  size_t paramCount() const { return net_.paramCount(); }
  size_t totalParamCount() const { return 2 * net_.paramCount(); }

  const S* params() const { return params_.data(); }
  const S* targetParams() const { return target_.data(); }
  // Write access to the parameters (gradient checks, tests). After the first call the forwards
  // round the weights on every call again (bf16), so that any write through the pointer, at any
  // time, is seen; see "bf16" above.
  S* mutableParams() {
    keep_rounded_ = false;
    return params_.data();
  }
  S* mutableTargetParams() {
    keep_rounded_ = false;
    return target_.data();
  }
  // True while the bf16 roundings of the parameters are kept (bf16 workspaces, no write access
  // handed out).
  bool keepsRoundedWeights() const { return keep_rounded_; }
  S* slotGrad(int slot) { return grads_[slot].data(); }
  const S* slotGrad(int slot) const { return grads_[slot].data(); }
  nn::AdamT<S>& optimizer() { return adam_; }
  const nn::AdamT<S>& optimizer() const { return adam_; }

  // Q1 then Q2 from rng with the given scheme, then targets = online copies.
  void initialize(nn::Init init, Rng& rng);
  void copyOnlineToTarget();

  // Q values of rows [r0, r1) of x (leading dimension inputSize()) into q1[r], q2[r]
  // (q2 = nullptr: Q1 only). target = true uses the target parameters. Overwrites the
  // activations kept for backward.
  void forward(bool target, const S* x, int r0, int r1, S* q1, S* q2);
  // After forward(false, x, r0, r1, ...): dL/dparams of both critics for dL/dq1, dL/dq2 (per
  // row) into slotGrad(slot).
  void backwardParams(const S* x, int r0, int r1, const S* dq1, const S* dq2, int slot);
  // After forward(false, ...): dL/da = dL/dq1 dQ1/da + dL/dq2 dQ2/da (dq2 = nullptr: Q1 only)
  // into dact + r*act_dim for rows [r0, r1); no parameter gradients.
  void backwardActions(const S* x, int r0, int r1, const S* dq1, const S* dq2, S* dact);

  // The same for critic k alone (0 = Q1, 1 = Q2), so that two threads can each own a critic:
  // forwardOne writes q[r]; backwardParamsOne writes critic k's gradient (paramCount() values)
  // to grad; backwardActionsOne overwrites dact rows with dL/dq_k dQ_k/da. Critic k uses its
  // own workspace, so calls for different k may run concurrently.
  void forwardOne(int k, bool target, const S* x, int r0, int r1, S* q);
  void backwardParamsOne(int k, const S* x, int r0, int r1, const S* dq, S* grad);
  void backwardActionsOne(int k, const S* x, int r0, int r1, const S* dq, S* dact);

  // Optimiser step in the split form: beginStep() once, then stepRange() on disjoint ranges of
  // [0, totalParamCount()): Adam with g = sum of slotGrad(0 .. num_slots-1), then Polyak on
  // the same range (cache-friendly; nothing between the two reads either buffer).
  void beginStep() { adam_.beginStep(); }
  void stepRange(size_t begin, size_t end, int num_slots, double tau);
  // Polyak alone on [begin, end).
  void polyakRange(size_t begin, size_t end, double tau);

  void save(std::ostream& os) const;
  void load(std::istream& is);

 private:
  int obs_dim_, act_dim_;
  nn::MlpT<S> net_;
  std::vector<S> params_, target_;
  std::vector<std::vector<S>> grads_;
  nn::AdamT<S> adam_;
  nn::MlpWorkspace<S> ws1_, ws2_;
  std::vector<S> dact2_;
  // bf16: the roundings of params_ and target_ (same layout), kept while keep_rounded_
  std::vector<uint16_t> rounded_, rounded_target_;
  bool keep_rounded_ = false;
  // Rounds params_ and target_ whole (after a write that did not round as it went).
  void roundAll();
};

using TwinCritic = TwinCriticT<float>;

// target <- target * (1 - tau) + tau * online on [begin, end), the formula above.
template <class S>
void polyakUpdate(S* target, const S* online, size_t begin, size_t end, double tau);

}  // namespace cemsac::rl
