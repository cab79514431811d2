// The critic side that SAC and TD3 share: the twin critics with their targets and optimiser
// (TwinCriticT), the critic inputs and per-row buffers, the critic loss and its gradient, the
// optimiser step, and the thread team with its split of the work.
//
// One update() on a batch (s, a, r, s', terminated):
//   the agent writes its target actions a' into the action columns of targetInput() (SAC:
//   a' ~ pi(.|s') and log pi(a'|s'); TD3: the smoothed target actor), through a callback;
//   y = r + gamma (1 - terminated) (min_j Q'_j(s', a') - alpha log pi(a'|s')), without the
//   entropy term when no log pi is given (TD3);
//   L_Q = mean (Q1(s, a) - y)^2 + mean (Q2(s, a) - y)^2, dL/dQ_i = 2 (Q_i - y) / B;
//   one Adam step on both critics (the slots' gradients summed in slot order), Polyak (tau) on
//   the targets in the same pass.
// Threads: with 2, the target actions are computed on two row blocks, then thread k owns
// critic k over the whole batch (its target forward, loss, gradient, Adam and Polyak range):
// critic GEMMs keep all rows, each core reads one critic's weights, and no gradient is reduced.
// Any other count > 1 splits the rows into blocks, one gradient slot each, then the parameter
// range of the step. Deterministic for a given count.
//
// The per-row math is Eigen array expressions over the flat buffers (Eigen::Map: no copies, no
// allocation), elementwise in the order of the formulas above; the loss statistics accumulate
// in double in row order. Every buffer is sized at construction.
#pragma once

#include <istream>
#include <memory>
#include <ostream>
#include <vector>

#include <cemsac_common/rng.hpp>

#include "cemsac/nn/adam.hpp"
#include "cemsac/nn/mlp.hpp"
#include "cemsac/rl/batch.hpp"
#include "cemsac/rl/critic.hpp"
#include "cemsac/util/thread_team.hpp"

namespace cemsac::rl {

template <class S>
class CriticEnsembleT {
 public:
  // max_rows: the largest batch; threads: 1 .. TwinCriticT<S>::kMaxSlots (checked by the
  // agents' configs); gamma: the discount; tau: the Polyak factor.
  CriticEnsembleT(int obs_dim, int act_dim, const std::vector<int>& hidden, int max_rows, int threads,
                  const nn::AdamConfig& adam, double gamma, double tau,
                  nn::Activation activation = nn::Activation::kRelu, const nn::GemmConfig& gemm = nn::GemmConfig{});
  ~CriticEnsembleT();
  CriticEnsembleT(const CriticEnsembleT&) = delete;
  CriticEnsembleT& operator=(const CriticEnsembleT&) = delete;

  TwinCriticT<S>& twin() { return twin_; }
  const TwinCriticT<S>& twin() const { return twin_; }
  int threads() const { return threads_; }
  // Leading dimension of the inputs: obs_dim + act_dim.
  int width() const { return twin_.inputSize(); }

  // f(slot) for slot 0 .. threads() - 1, on the team when threads() > 1 (f(0) otherwise).
  template <class F>
  void parallel(F& f) {
    if (team_) {
      team_->run(f);
    } else {
      f(0);
    }
  }

  // Row buffers of max_rows rows: the critic input [s | a] (the agents' actor steps put their
  // own actions into its action columns once the critic step is done), the target input
  // [s' | a'], Q1 and Q2 of the last forward pass, their loss gradients, and the targets y.
  S* input() { return xc_.data(); }
  S* targetInput() { return xn_.data(); }
  S* q1() { return q1_.data(); }
  S* q2() { return q2_.data(); }
  S* dq1() { return dq1_.data(); }
  S* dq2() { return dq2_.data(); }
  const S* y() const { return y_.data(); }

  // One critic update (see the header). target_actions(r0, r1) writes a' of rows [r0, r1) into
  // the action columns of targetInput() (and log pi into logp_next[r], when given); the rows'
  // s, a and s' are in the inputs already when it runs. Calls for different row blocks may run
  // concurrently.
  template <class TargetActions>
  void update(const BatchView<S>& b, TargetActions& target_actions, const S* logp_next, S alpha);
  // The loss and its parameter gradient on rows [r0, r1) into gradient slot `slot`, without a
  // step (an empty range gives a zero gradient): update()'s row-block path, and the agents'
  // single-threaded loss pieces for tests.
  template <class TargetActions>
  void lossRows(const BatchView<S>& b, TargetActions& target_actions, const S* logp_next, S alpha, int r0, int r1,
                int slot);

  // Statistics of the last update(): L_Q (the slots' shares, summed in slot order) and the sum
  // of Q1(s, a) + Q2(s, a) over the batch. slotLoss(slot): the share of one slot (lossRows).
  double loss() const;
  double qSum() const;
  double slotLoss(int slot) const { return partial_[slot].loss; }

  // Checkpoint: the twin critics (TwinCriticT::save), byte for byte.
  void initialize(nn::Init init, Rng& rng) { twin_.initialize(init, rng); }
  void save(std::ostream& os) const { twin_.save(os); }
  void load(std::istream& is) { twin_.load(is); }

 private:
  struct alignas(64) Partial {
    double loss = 0, q_sum = 0;
  };
  // s, a into input() and s' into targetInput(), rows [r0, r1).
  void copyInputs(const BatchView<S>& b, int r0, int r1);
  // y = r + gamma (1 - terminated) (min(q1t, q2t) - alpha logp) for rows [r0, r1) into y.
  void targets(const BatchView<S>& b, const S* logp_next, S alpha, int r0, int r1, S* y) const;
  // lossRows() after the target actions of the rows.
  void lossAfterTargets(const BatchView<S>& b, const S* logp_next, S alpha, int r0, int r1, int slot);
  // update() with two threads after the target actions: critic k on thread k.
  void updateTwoThreads(const BatchView<S>& b, const S* logp_next, S alpha);
  // Adam (the slots' gradients summed) and Polyak, the parameter range split over the team.
  void stepSlots();

  int threads_;
  double gamma_, tau_;
  TwinCriticT<S> twin_;
  std::vector<S> xc_, xn_;
  std::vector<S> q1t_, q2t_, y_, y2_, q1_, q2_, dq1_, dq2_;
  std::vector<Partial> partial_;
  std::unique_ptr<util::ThreadTeam> team_;
};

template <class S>
template <class TargetActions>
void CriticEnsembleT<S>::lossRows(const BatchView<S>& b, TargetActions& target_actions, const S* logp_next, S alpha,
                                  int r0, int r1, int slot) {
  if (r0 >= r1) {
    // an empty share (batch smaller than the team) contributes a zero gradient
    partial_[slot] = Partial();
    std::fill(twin_.slotGrad(slot), twin_.slotGrad(slot) + twin_.totalParamCount(), S(0));
    return;
  }
  copyInputs(b, r0, r1);
  target_actions(r0, r1);
  lossAfterTargets(b, logp_next, alpha, r0, r1, slot);
}

template <class S>
template <class TargetActions>
void CriticEnsembleT<S>::update(const BatchView<S>& b, TargetActions& target_actions, const S* logp_next, S alpha) {
  const int B = b.size, T = threads_;
  if (T == 2) {
    auto rows = [&](int slot) {
      int64_t r0, r1;
      util::ThreadTeam::share(B, slot, 2, &r0, &r1);
      copyInputs(b, static_cast<int>(r0), static_cast<int>(r1));
      target_actions(static_cast<int>(r0), static_cast<int>(r1));
    };
    team_->run(rows);
    updateTwoThreads(b, logp_next, alpha);
    return;
  }
  auto rows = [&](int slot) {
    int64_t r0, r1;
    util::ThreadTeam::share(B, slot, T, &r0, &r1);
    lossRows(b, target_actions, logp_next, alpha, static_cast<int>(r0), static_cast<int>(r1), slot);
  };
  parallel(rows);
  stepSlots();
}

using CriticEnsemble = CriticEnsembleT<float>;

}  // namespace cemsac::rl
