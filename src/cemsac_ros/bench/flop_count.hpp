// Analytic FLOP counts of one update, the method of shared/bench/README.md: a dense layer costs
// 2 * in * out FLOPs per sample forward; its weight gradient another 2 * in * out; its input
// gradient 2 * in * out, counted only where the update needs it (never for the first layer's
// observation columns; a critic's first layer only for its action columns when the actor needs
// dQ/da). Bias, activation, loss, Adam and Polyak passes are O(params) or O(batch * width) and
// not counted (under 1 % here). One SAC update (batch 256, 256-256) counts 561 MFLOP at Hopper
// (11, 3), 577 M HalfCheetah (17, 6), 717 M Ant (111, 8), 1121 M Humanoid (376, 17).
#pragma once

#include <vector>

namespace cemsac::bench {

struct NetMacs {
  double forward = 0;      // sum in * out
  double above_first = 0;  // sum over layers after the first: the input-gradient work
  double first_out = 0;    // width of the first layer's output
};

inline NetMacs netMacs(int in, const std::vector<int>& hidden, int out) {
  std::vector<int> s{in};
  s.insert(s.end(), hidden.begin(), hidden.end());
  s.push_back(out);
  NetMacs m;
  for (size_t l = 0; l + 1 < s.size(); ++l) {
    m.forward += double(s[l]) * s[l + 1];
    if (l > 0) m.above_first += double(s[l]) * s[l + 1];
  }
  m.first_out = s[1];
  return m;
}

// SAC (rl/sac.hpp): target (actor on s', both target critics), critic step (both critics:
// forward, weight gradients, input gradients above the first layer), actor step (actor forward,
// both critics forward and backward to the action, actor weight and input gradients).
inline double sacUpdateFlops(int obs, int act, const std::vector<int>& hidden, int batch) {
  const NetMacs a = netMacs(obs, hidden, 2 * act), q = netMacs(obs + act, hidden, 1);
  const double target = a.forward + 2 * q.forward;
  const double critic = 2 * (q.forward + q.forward + q.above_first);
  const double actor = a.forward + 2 * (q.forward + q.above_first + act * q.first_out) + a.forward + a.above_first;
  return 2.0 * batch * (target + critic + actor);
}

// TD3 critic update (rl/td3.hpp): target actor on s', both target critics, both critics'
// forward, weight and input gradients above the first layer.
inline double td3CriticFlops(int obs, int act, const std::vector<int>& hidden, int batch) {
  const NetMacs a = netMacs(obs, hidden, act), q = netMacs(obs + act, hidden, 1);
  return 2.0 * batch * (a.forward + 2 * q.forward + 2 * (2 * q.forward + q.above_first));
}

// TD3 actor update: actor forward, Q1 forward and backward to the action, actor gradients.
inline double td3ActorFlops(int obs, int act, const std::vector<int>& hidden, int batch) {
  const NetMacs a = netMacs(obs, hidden, act), q = netMacs(obs + act, hidden, 1);
  return 2.0 * batch * (a.forward + q.forward + q.above_first + act * q.first_out + a.forward + a.above_first);
}

}  // namespace cemsac::bench
